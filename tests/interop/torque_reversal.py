#!/usr/bin/env python3
"""A torque reversal through the backlash, driven into the node from an independent DDS peer
(Eclipse Cyclone DDS, with the types of msg/*.msg: see cyclone_peer.py, whose Peer this uses).

Starts the node (`gearbox-twin run`, the 4-planet OH-58 preset, its real model; run this under
scripts/isolated), publishes operating_point at 1620 rpm (169.65 rad/s) and +1412 N*m, then
steps the torque to -1412 N*m (braking) and checks from the node's published windows:

  - the negative torque is accepted: no /diagnostics status names `input_torque` (a rejection
    would, naming the field and its range) while /diagnostics keeps arriving, and the windows
    after the reversal carry the coast-flank loads below, not the last valid +1412 N*m;
  - contact is on the coast flanks: each planet's mean bearing force vector reverses
    (cosine to the +1412 N*m vector below -0.99: the mesh forces reverse with the torque, and
    their lines of action mirror about the tangent, which turns the sum by a few degrees), and
    the sun's and the ring's largest tensile fillet stress moves to the other flank of their
    teeth (the loaded flank's fillet is in tension; the sun and ring are loaded on their
    positive flanks when the sun drives and on their negative ones on the coast side,
    crates/core/src/model/mod.rs `ContactPair::flanks`);
  - the loads stay bounded: every window's planet peak bearing force after the reversal is at
    most 3.21 x the planet's mean at +1412 N*m. 3.21 = 1 + sqrt(4 + 2 theta_g/theta_s), the
    undamped one-degree-of-freedom energy bound of a load path stepped from +T to -T across
    an angular backlash theta_g, with theta_g/theta_s = 0.444 measured from the model's own
    sun twist (tests/model_torque_reversal_loads_the_coast_flanks.rs, which also finds 2.74 x);
  - the loads settle to the +1412 N*m magnitudes (mirror symmetry of the involute flanks): the
    mean over the settled windows (stamped from 0.3 s after the reversal on) of each planet's
    mean bearing force within 1% of its mean at +1412 N*m (the model test measures 0.03%
    over 0.1 s; 1% leaves room for the windows' mesh phase and for windows the node skips);
  - the status never says FAULT and no step is quarantined;
  - SIGTERM shuts the node down with exit code 0.

Every wait is on a condition with a generous timeout, never on the node's speed.
Usage: torque_reversal.py NODE_BINARY CACHE_DIR
"""

import math
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import cyclone_peer as cp  # noqa: E402

SPEED = 169.65
RATED = 1412.0
FACTOR = 3.21
SETTLE_NS = 300_000_000
WINDOWS = 30
FLANK_POSITIVE, FLANK_NEGATIVE = 0, 1


def collect(peer, torque, pred, seconds):
    """Feeds `torque` at 50 Hz until pred() holds (True) or `seconds` pass (False)."""
    end = time.time() + seconds
    while time.time() < end:
        peer.op(SPEED, torque)
        peer.poll()
        if pred():
            return True
        time.sleep(0.02)
    return False


def windows_from(peer, t0):
    return [m for m in peer.got["bearing_loads"][0] if cp.ns_of(m.header.stamp) >= t0]


def windows_ending_after(peer, t0):
    return [m for m in peer.got["bearing_loads"][0]
            if cp.ns_of(m.header.stamp) + cp.ns_of(m.window.duration) > t0]


def stresses_from(peer, t0):
    return [m for m in peer.got["critical_stress"][0] if cp.ns_of(m.header.stamp) >= t0]


def reversal(peer):
    first = peer.wait_for(lambda n, m: n == "bearing_loads", 120.0)
    cp.check(first is not None, "bearing_loads arrive at +1412 N*m")
    # Settle at +1412 N*m, then collect WINDOWS windows.
    t_settled = time.time_ns() + SETTLE_NS
    ok = collect(peer, RATED, lambda: len(windows_from(peer, t_settled)) >= WINDOWS, 120.0)
    cp.check(ok, f"{WINDOWS} windows at +1412 N*m")
    drive = windows_from(peer, t_settled)
    drive_stress = stresses_from(peer, t_settled)
    n = len(drive[-1].planets)
    mean = [sum(w.planets[i].mean_magnitude for w in drive) / len(drive) for i in range(n)]
    # Each planet's load as (radial, tangential), its components along the pin.
    vec = [(sum(w.planets[i].mean_radial_force for w in drive),
            sum(w.planets[i].mean_tangential_force for w in drive)) for i in range(n)]
    print(f"  +1412 N*m: planet mean bearing force {[round(x) for x in mean]} N", flush=True)
    cp.check(all(5e3 < x < 5e4 for x in mean), "planet loads plausible at +1412 N*m")
    for name in ("sun", "ring"):
        flanks = {getattr(m, name).max_tensile_flank for m in drive_stress}
        cp.check(flanks == {FLANK_POSITIVE},
                 f"+1412 N*m: the {name}'s max tensile fillet is on its positive flank ({flanks})")

    # The reversal: every window that ends after it (the first -1412 N*m message is stamped
    # after t_rev; the window holding the step may start before it).
    t_rev = time.time_ns()
    t_after = t_rev + SETTLE_NS
    ok = collect(peer, -RATED, lambda: len(windows_from(peer, t_after)) >= WINDOWS
                 and sum(cp.ns_of(m.header.stamp) >= t_rev for m in peer.got["diagnostics"][0]) >= 2,
                 120.0)
    cp.check(ok, f"{WINDOWS} windows at -1412 N*m and /diagnostics arriving")
    diagnostics = [m for m in peer.got["diagnostics"][0] if cp.ns_of(m.header.stamp) >= t_rev]
    cp.check(len(diagnostics) >= 2, f"{len(diagnostics)} /diagnostics arrays after the reversal")
    rejected = [s.message for m in diagnostics for s in m.status if "input_torque" in s.message]
    cp.check(not rejected, f"no rejection of the negative torque on /diagnostics {rejected[:1]}")
    reversed_ = windows_ending_after(peer, t_rev)
    # A node that lags by more than max_lag skips ahead (flag 2) and may skip the crossing
    # itself; the transient is then bounded by the model test alone. Say which happened.
    seen = any(cp.ns_of(w.header.stamp) < t_rev for w in reversed_)
    skipped = sum(1 for w in reversed_ if w.window.flags & 2)
    print(f"  note: the window under way at the reversal {'was' if seen else 'was NOT'} "
          f"published; {skipped} windows skipped ahead", flush=True)
    peak = max(w.planets[i].peak_magnitude for w in reversed_ for i in range(n))
    bound = FACTOR * max(mean)
    cp.check(all(math.isfinite(w.planets[i].peak_magnitude) for w in reversed_ for i in range(n)),
             "every load finite through the reversal")
    cp.check(peak <= bound, f"peak planet bearing force through the reversal {peak:.0f} N <= "
             f"{FACTOR} x {max(mean):.0f} N = {bound:.0f} N ({peak / max(mean):.2f} x)")
    coast = windows_from(peer, t_after)
    after = [sum(w.planets[i].mean_magnitude for w in coast) / len(coast) for i in range(n)]
    print(f"  -1412 N*m: planet mean bearing force {[round(x) for x in after]} N", flush=True)
    for i in range(n):
        d = after[i] / mean[i] - 1.0
        cp.check(abs(d) <= 0.01, f"planet {i + 1}: mean {after[i]:.0f} N vs {mean[i]:.0f} N at "
                 f"+1412 N*m ({100 * d:+.3f}%, within 1%)")
        v = (sum(w.planets[i].mean_radial_force for w in coast),
             sum(w.planets[i].mean_tangential_force for w in coast))
        cos = (v[0] * vec[i][0] + v[1] * vec[i][1]) / (math.hypot(*v) * math.hypot(*vec[i]))
        cp.check(cos < -0.99, f"planet {i + 1}: mean force (radial, tangential) reversed (cosine {cos:.4f})")
    coast_stress = stresses_from(peer, t_after)
    cp.check(len(coast_stress) > 0, "critical_stress windows at -1412 N*m")
    for name in ("sun", "ring"):
        flanks = {getattr(m, name).max_tensile_flank for m in coast_stress}
        cp.check(flanks == {FLANK_NEGATIVE},
                 f"-1412 N*m: the {name}'s max tensile fillet moved to its negative flank ({flanks})")
    status = [m for m in peer.got["status"][0] if cp.ns_of(m.header.stamp) >= t_rev]
    cp.check(len(status) > 0 and all(m.state != 5 for m in status), "status never FAULT")
    q = status[-1].quarantined_steps - status[0].quarantined_steps
    cp.check(q == 0, f"no step quarantined through the reversal ({q})")


def main():
    # argv: MODE (the one scenario, `reversal`) NODE_BINARY CACHE_DIR, as tests/interop_common runs it.
    binary, cache = sys.argv[2], sys.argv[3]
    params = "/**:\n  ros__parameters:\n    input_timeout: 0.3\n    max_lag: 0.2\n"
    proc = cp.start_node(binary, cache, params)
    peer = cp.Peer()
    sys.exit(cp.run_scenario(proc, lambda: reversal(peer), 30))


if __name__ == "__main__":
    main()
