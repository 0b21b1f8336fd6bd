//! The contact LCP of each solve: which candidates enter it (those loaded at the last solve,
//! and those the last contact displacement says may touch; the rest are checked exactly after
//! the solve and added if they would penetrate), its assembly
//! W = Gᵀ K_eff⁻¹ G + C_el (the elastic compliances from the FE tables, the real-time tier's
//! Hertz near field linearised about the last load), the solve, K_eff⁻¹ G λ, and the loaded
//! pairs kept as the next solve's warm start.

use super::integration::Integration;
use super::integrator::Integrator;
use super::search::{ContactPair, PairKey, hertz_half_width};
use super::{Params, dof_bit};
use crate::contact::{LcpReport, LcpSolver, LcpStatus};
use crate::fe::tables::{GearId, LoadSpread, TablePoint};
use std::f64::consts::PI;

/// Candidates whose estimated gap is below this enter the LCP at once [m]; the rest are
/// checked exactly after the solve. A margin over zero saves re-solves when the estimate
/// (the last step's contact displacement) misses a pair that comes into contact.
const SCREEN_GAP: f64 = 5e-6;

/// Lightest load, as a fraction of the mesh's nominal load, whose Hertz half-width the
/// real-time tier's near field assumes (see `Params::with_spread`).
const LIGHTEST_SPREAD: f64 = 0.1;

/// Offset of tooth `a` from tooth `b` on a gear of `z` teeth, in (−z/2, z/2].
/// Both teeth are indices in 0..z (as the contact search gives them), so one conditional add
/// replaces the remainder: this runs for every pair of pairs in the LCP, twice, every step,
/// and a 64-bit division costs tens of cycles.
fn tooth_offset(a: usize, b: usize, z: usize) -> i64 {
    debug_assert!(a < z && b < z, "teeth {a}, {b} of {z}");
    let (a, b, z) = (a as i64, b as i64, z as i64);
    let d = if a >= b { a - b } else { a - b + z };
    if d > z / 2 { d - z } else { d }
}

/// Tooth offsets of one contact pair from another on the gear A (sun or ring) and on the
/// planet, where the two share the gear and the tables reach (|offset| ≤
/// [`crate::fe::tables::NEIGHBOURS`]); [`Shared::NONE`] elsewhere. Two bytes: the contact
/// solve finds and keeps these for many pairs of pairs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Shared([i8; 2]);

impl Shared {
    const NONE: i8 = i8::MIN;
    /// No gear shared within the tables' reach.
    const NOTHING: Shared = Shared([Shared::NONE; 2]);
    /// A pair and itself.
    const ITSELF: Shared = Shared([0, 0]);

    fn near(offset: i64) -> i8 {
        if offset.abs() <= crate::fe::tables::NEIGHBOURS {
            offset as i8
        } else {
            Shared::NONE
        }
    }
    fn a(self) -> Option<i64> {
        (self.0[0] != Shared::NONE).then_some(i64::from(self.0[0]))
    }
    fn b(self) -> Option<i64> {
        (self.0[1] != Shared::NONE).then_some(i64::from(self.0[1]))
    }
    fn any(self) -> bool {
        self != Shared::NOTHING
    }
}

/// What the contact solves of one step report: the last solve's LCP and counts, the rounds
/// of every solve, and whether the search and the LCP kept every candidate.
#[derive(Debug, Clone, Copy)]
pub(super) struct ContactSolve {
    pub(super) report: LcpReport,
    pub(super) candidates: usize,
    pub(super) unknowns: usize,
    pub(super) rounds: usize,
    pub(super) complete: bool,
}

impl Default for ContactSolve {
    fn default() -> Self {
        ContactSolve {
            report: LcpReport {
                status: LcpStatus::Solved,
                iterations: 0,
                residual: 0.0,
                active: 0,
            },
            candidates: 0,
            unknowns: 0,
            rounds: 0,
            complete: true,
        }
    }
}

/// The LCP's scratch, sized once, and the contact memory that carries from solve to solve.
pub(super) struct ContactLcp {
    /// Free gap of each candidate and whether it is in the LCP.
    free_gap: Vec<f64>,
    selected: Vec<bool>,
    /// The pairs of the LCP and their free gaps.
    pub(super) active: Vec<ContactPair>,
    /// The flank points of `active`'s pairs in the FE tables ([`ContactPair::locate`]).
    active_points: Vec<[TablePoint; 2]>,
    active_gap: Vec<f64>,
    /// Pairs that carried load at the last solve (warm start) and the displacement
    /// K_eff⁻¹ G μ (the next solve's estimate of the contact displacement).
    loaded_prev: Vec<(PairKey, f64)>,
    pub(super) contact_disp: Vec<f64>,
    /// `loaded_prev` at the start of the step, restored when the step is rejected.
    loaded_at_start: Vec<(PairKey, f64)>,
    /// [`SCREEN_GAP`]; a test sets it to infinity (every candidate in the LCP).
    pub(super) screen_gap: f64,
    kg: Vec<f64>,
    /// Per LCP pair: [`dof_bit`] masks of its dofs and of the rows its column of K_eff⁻¹ G
    /// can reach (`assemble`).
    active_masks: Vec<(u64, u64)>,
    /// The LCP pairs loaded in this round, and those of them that share a tooth with the
    /// candidate being checked (`solve`).
    loaded_now: Vec<usize>,
    coupled: Vec<(usize, Shared)>,
    w: Vec<f64>,
    rhs_lcp: Vec<f64>,
    pub(super) solver: LcpSolver,
}

impl ContactLcp {
    /// For `capacity` unknowns ([`Params::max_unknowns`]) on `n` degrees of freedom.
    pub(super) fn new(n: usize, capacity: usize) -> ContactLcp {
        ContactLcp {
            free_gap: vec![0.0; capacity],
            selected: vec![false; capacity],
            active: Vec::with_capacity(capacity),
            active_points: Vec::with_capacity(capacity),
            active_gap: vec![0.0; capacity],
            loaded_prev: Vec::with_capacity(capacity),
            contact_disp: vec![0.0; n],
            loaded_at_start: Vec::with_capacity(capacity),
            screen_gap: SCREEN_GAP,
            kg: vec![0.0; n * capacity],
            active_masks: vec![(0, 0); capacity],
            loaded_now: Vec::with_capacity(capacity),
            coupled: Vec::with_capacity(capacity),
            w: vec![0.0; capacity * capacity],
            rhs_lcp: vec![0.0; capacity],
            solver: LcpSolver::new(capacity),
        }
    }

    /// A step begins: a rejected step keeps the state, and with it the loads the next step's
    /// contact linearises about (the solves update them as they go).
    pub(super) fn begin_step(&mut self) {
        self.loaded_at_start.clear();
        self.loaded_at_start.extend_from_slice(&self.loaded_prev);
    }

    /// The step was rejected (a non-finite position): the contact memory of its start back,
    /// the contact displacement cleared.
    pub(super) fn reject(&mut self) {
        self.contact_disp.iter_mut().for_each(|x| *x = 0.0);
        self.loaded_prev.clear();
        self.loaded_prev.extend_from_slice(&self.loaded_at_start);
    }

    /// The LCP of the candidates `pairs` about the predicted state, with the free solution
    /// (`x`): K_eff⁻¹ G λ into `contact_disp` and the loaded pairs for the next solve's warm
    /// start; the report and counts into `solve`.
    #[allow(clippy::needless_range_loop)]
    pub(super) fn solve(
        &mut self,
        p: &Params,
        integrator: &Integrator,
        pairs: &[ContactPair],
        x: &Integration,
        solve: &mut ContactSolve,
    ) {
        let n = integrator.n;
        let (q_free, q_pred) = (&x.q_free, &x.q_pred);
        let m_all = pairs.len();
        let mut complete = true;
        // Which candidates enter the LCP. Each candidate's free gap r_k = g(q̃) + g_kᵀ(q_free − q̃)
        // is cheap; the estimate r_k + g_kᵀ δq_prev (δq_prev: the displacement the contact
        // loads caused last step) says which pairs can touch. Pairs loaded last step always
        // enter; the rest are checked exactly after the solve and added if they would
        // penetrate, so pruning never changes the solution (it only keeps W small).
        self.active.clear();
        self.active_points.clear();
        let mut cursor = 0;
        for k in 0..m_all {
            let pair = &pairs[k];
            let (dofs, gr, nd) = pair.dofs();
            let (mut free_gap, mut estimate) = (pair.sep.gap, 0.0);
            for d in 0..nd {
                free_gap += gr[d] * (q_free[dofs[d]] - q_pred[dofs[d]]);
                estimate += gr[d] * self.contact_disp[dofs[d]];
            }
            self.free_gap[k] = free_gap;
            // Keys are unique and the candidates come in nearly the order of last solve's
            // loaded pairs: the search starts after the last match.
            let key = pair.key();
            let (head, tail) = self
                .loaded_prev
                .split_at(cursor.min(self.loaded_prev.len()));
            let found = tail
                .iter()
                .position(|(k, _)| *k == key)
                .map(|j| j + head.len())
                .or_else(|| head.iter().position(|(k, _)| *k == key));
            if let Some(j) = found {
                cursor = j + 1;
            }
            let prev = found.map(|j| &self.loaded_prev[j]);
            let loaded_before = prev.is_some();
            self.selected[k] = loaded_before || free_gap + estimate < self.screen_gap;
            if self.selected[k] {
                self.solver.set_warm_start(self.active.len(), loaded_before);
                let pair = p.with_spread(*pair, prev.map_or(0.0, |l| l.1));
                self.active_points.push(pair.locate(&p.tables));
                self.active.push(pair);
                self.active_gap[self.active.len() - 1] = free_gap;
            }
        }
        let tolerance = 1e-13;
        let mut rounds = 0;
        let (report, s) = loop {
            rounds += 1;
            let s = self.active.len();
            self.assemble(p, integrator, s);
            let report = self
                .solver
                .solve(&self.w[..s * s], &self.rhs_lcp[..s], tolerance);
            // δq = K_eff⁻¹ G μ, then the exact gaps of the pairs left out.
            let mu = self.solver.lambda(s);
            for i in 0..n {
                let row = &self.kg[i * s..(i + 1) * s];
                self.contact_disp[i] = row.iter().zip(mu).map(|(k, m)| k * m).sum();
            }
            let before = s;
            self.loaded_now.clear();
            self.loaded_now.extend((0..before).filter(|&c| mu[c] > 0.0));
            for k in 0..m_all {
                if self.selected[k] {
                    continue;
                }
                let pair = &pairs[k];
                let (dofs, gr, nd) = pair.dofs();
                let mut w = self.free_gap[k];
                for d in 0..nd {
                    w += gr[d] * self.contact_disp[dofs[d]];
                }
                // The elastic coupling to the loaded pairs is at least −bound (see
                // `coupling_bound`): a candidate open by more than that cannot touch, and
                // its coupling need not be read from the tables (most candidates are the
                // open coast flanks). The test is exact: it skips only candidates that the
                // full sum would leave out. The loaded pairs that share a tooth with the
                // candidate within the tables' reach are kept for the read.
                self.coupled.clear();
                let mut bound = 0.0;
                for &c in &self.loaded_now {
                    let other = &self.active[c];
                    let shared = p.shared_teeth(pair, other);
                    if shared.any() {
                        self.coupled.push((c, shared));
                        bound += mu[c] * p.coupling_bound(pair, other, shared);
                    }
                }
                if w - bound >= -tolerance {
                    continue;
                }
                let points = pair.locate(&p.tables);
                for &(c, shared) in &self.coupled {
                    // (Pairs that share no tooth within the tables' reach add nothing.)
                    let (other, at_other) = (&self.active[c], &self.active_points[c]);
                    w += p.pair_compliance(pair, &points, other, at_other, shared) * mu[c];
                }
                if w < -tolerance {
                    if self.active.len() >= p.max_unknowns {
                        complete = false;
                        continue;
                    }
                    self.selected[k] = true;
                    let pair = p.with_spread(*pair, 0.0);
                    self.active_points.push(points);
                    self.active.push(pair);
                    self.active_gap[self.active.len() - 1] = self.free_gap[k];
                }
            }
            if self.active.len() == before {
                break (report, s);
            }
            for a in before..self.active.len() {
                self.solver.set_warm_start(a, false);
            }
        };
        // The pairs that carry load, for the next solve's warm start.
        let mu = self.solver.lambda(s);
        self.loaded_prev.clear();
        for (c, pair) in self.active.iter().enumerate() {
            if mu[c] > 0.0 {
                self.loaded_prev.push((pair.key(), mu[c]));
            }
        }
        solve.report = report;
        solve.candidates = m_all;
        solve.unknowns = s;
        solve.rounds += rounds;
        solve.complete &= complete;
    }

    /// The LCP of the `s` active pairs: K_eff⁻¹ G (n × s, in `kg`),
    /// W = Gᵀ K_eff⁻¹ G + C_el (symmetrised) and rhs = the free gaps.
    #[allow(clippy::needless_range_loop)]
    fn assemble(&mut self, p: &Params, integrator: &Integrator, s: usize) {
        let n = integrator.n;
        // K_eff⁻¹ couples only the bodies a bearing path joins (with the carrier held, none:
        // it is block-diagonal per body), so each column of K_eff⁻¹ G has a few non-zeros; the
        // sum runs over the non-zeros of K_eff⁻¹'s columns in the same order as the dense sum.
        // Each pair also records its dofs and the rows its column can reach (bit masks).
        self.kg[..n * s].fill(0.0);
        for c in 0..s {
            let (dofs, gr, nd) = self.active[c].dofs();
            let (mut own, mut reach) = (0, 0);
            for d in 0..nd {
                own |= dof_bit(dofs[d]);
                reach |= integrator.inverse_reach[dofs[d]];
                for &(i, v) in integrator.k_eff_inv_columns.row(dofs[d]) {
                    self.kg[i * s + c] += v * gr[d];
                }
            }
            self.active_masks[c] = (own, reach);
        }
        for r in 0..s {
            let (dofs, gr, nd) = self.active[r].dofs();
            let own = self.active_masks[r].0;
            let mut tangent_drop = 0.0;
            for c in 0..=r {
                // Where column c of K_eff⁻¹ G is zero at every dof of pair r (pairs on bodies
                // no bearing path joins), each product is ±0 and the rigid part nothing.
                let rigid: f64 = if own & self.active_masks[c].1 != 0 {
                    (0..nd).map(|d| gr[d] * self.kg[dofs[d] * s + c]).sum()
                } else {
                    0.0
                };
                let (pr, pc) = (&self.active[r], &self.active[c]);
                let (pr_points, pc_points) = (&self.active_points[r], &self.active_points[c]);
                let elastic = if r == c {
                    let secant = p.own_compliance(pr, pr_points);
                    // Real-time pairs: the tangent (see `with_spread`), kept to at least half
                    // the secant so that W stays positive definite whatever the load and the
                    // read depth. The reference tier's strips (no load guess) keep the secant.
                    if pr.load_guess > 0.0 {
                        tangent_drop = p.hertz_tangent().min(0.5 * secant);
                    }
                    secant - tangent_drop
                } else {
                    // Most pairs of pairs share no tooth within the tables' reach.
                    let forth = p.shared_teeth(pr, pc);
                    if !forth.any() {
                        0.0
                    } else {
                        let back = p.shared_teeth(pc, pr);
                        0.5 * (p.pair_compliance(pr, pr_points, pc, pc_points, forth)
                            + p.pair_compliance(pc, pc_points, pr, pr_points, back))
                    }
                };
                self.w[r * s + c] = rigid + elastic;
            }
            // The tangent's offset δ(P₀) − δ'(P₀)P₀.
            self.rhs_lcp[r] = self.active_gap[r] + self.active[r].load_guess * tangent_drop;
        }
        // W is symmetric: its upper triangle from the lower.
        for r in 0..s {
            for c in 0..r {
                self.w[c * s + r] = self.w[r * s + c];
            }
        }
    }
}

/// The contact compliances the LCP reads, functions of the parameters alone.
impl Params {
    /// The pair with its load spread for the LCP. Real-time tier: Hertz's approach
    /// δ(P) = 2P/(π E' b)·[ln(2h/a(P)) − ν/(2(1 − ν))] per body, a ∝ √P, is not linear in the
    /// load, so the LCP takes its tangent about the load P₀ the pair carried last step (at
    /// least [`LIGHTEST_SPREAD`] of the mesh's nominal load): δ ≈ δ(P₀) + δ'(P₀)(P − P₀) with
    /// δ' = δ(P₀)/P₀ − 1/(π E* b) for both bodies. The secant δ(P₀)/P₀ alone would lag the
    /// load by a step; the tangent's error is second order in the step's load change. A pair
    /// coming into contact takes the tangent at the lightest load too: δ(P) is concave with an
    /// infinite slope at P = 0, and the tangent (which needs an approach of δ(P₀) − δ'P₀,
    /// 0.15 µm for the OH-58, before the pair carries load) stays closer to it than the
    /// secant through the origin: against the reference tier the sun bearing force differs by
    /// 4.95% rms with it and 5.24% with the secant (4 planets, nominal, docs/verify.md). The
    /// reference tier's strips are linear and keep theirs.
    fn with_spread(&self, mut pair: ContactPair, prev_load: f64) -> ContactPair {
        if !pair.is_strip() {
            let line_load =
                (prev_load / self.set.face_width).max(LIGHTEST_SPREAD * self.nominal_line_load);
            pair.spread = LoadSpread::Hertz {
                half_width: hertz_half_width(&pair, line_load, self.contact_modulus),
            };
            pair.load_guess = line_load * self.set.face_width;
        }
        pair
    }

    /// The tangent's correction of a real-time pair's own compliance, 1/(π E* b) [m/N]
    /// (see [`Params::with_spread`]).
    fn hertz_tangent(&self) -> f64 {
        1.0 / (PI * self.contact_modulus * self.set.face_width)
    }

    /// An upper bound of |`pair_compliance(at, load)`| [m/N] without reading the tables, from
    /// their tooth offsets `shared` ([`Params::shared_teeth`]): for each shared gear the
    /// largest structural sample at that offset times 3 (the two nested four-point Lagrange
    /// stencils sum their weights' magnitudes to at most 1.63² = 2.7), and no bound (infinity)
    /// where the near field could enter (same tooth and flank of a shared gear: the reference
    /// tier's strips of one pair).
    fn coupling_bound(&self, at: &ContactPair, load: &ContactPair, shared: Shared) -> f64 {
        let (at_a, at_b) = at.flanks();
        let (load_a, load_b) = load.flanks();
        let k = |offset: i64| (offset + crate::fe::tables::NEIGHBOURS) as usize;
        let mut bound = 0.0;
        if let Some(offset) = shared.a() {
            if offset == 0 && at_a == load_a {
                return f64::INFINITY;
            }
            bound += self.structural_bound[usize::from(at.ring)][k(offset)];
        }
        if let Some(offset) = shared.b() {
            if offset == 0 && at_b == load_b {
                return f64::INFINITY;
            }
            bound += self.structural_bound[2][k(offset)];
        }
        bound
    }

    /// Tooth offsets of `at` from `load` on the gear A and on the planet they share, where
    /// the tables reach them (None: not shared, or more than
    /// [`crate::fe::tables::NEIGHBOURS`] teeth apart).
    fn shared_teeth(&self, at: &ContactPair, load: &ContactPair) -> Shared {
        let a = if at.ring == load.ring {
            let z = if at.ring {
                self.set.ring.teeth
            } else {
                self.set.sun.teeth
            };
            Shared::near(tooth_offset(at.sep.a_tooth, load.sep.a_tooth, z))
        } else {
            Shared::NONE
        };
        let b = if at.planet == load.planet {
            let z = self.set.planet.teeth;
            Shared::near(tooth_offset(at.sep.b_tooth, load.sep.b_tooth, z))
        } else {
            Shared::NONE
        };
        Shared([a, b])
    }

    /// [`Params::pair_compliance`] of a pair under its own load (W's diagonal), with the
    /// near field of a Hertz strip from the gears' Weber constants: the same figure.
    fn own_compliance(&self, pair: &ContactPair, points: &[TablePoint; 2]) -> f64 {
        let half_width = match pair.spread {
            LoadSpread::Hertz { half_width } if half_width >= 0.0 => half_width,
            _ => return self.pair_compliance(pair, points, pair, points, Shared::ITSELF),
        };
        let a_gear = self.tables.gear(pair.a_gear());
        let a_weber = &self.weber[usize::from(pair.ring)];
        let planet = &self.tables.planet;
        let mut c = 0.0;
        c += a_gear.structural_compliance_at(&points[0], &points[0], 0)
            + a_weber.approach(half_width);
        c += planet.structural_compliance_at(&points[1], &points[1], 0)
            + self.weber[2].approach(half_width);
        c
    }

    /// Elastic compliance [m/N] of pair `at` under a unit load on pair `load`: the sum over
    /// the gears the two pairs share within the tables' reach, at their tooth offsets
    /// `shared` ([`Params::shared_teeth`] of the two).
    fn pair_compliance(
        &self,
        at: &ContactPair,
        at_points: &[TablePoint; 2],
        load: &ContactPair,
        load_points: &[TablePoint; 2],
        shared: Shared,
    ) -> f64 {
        let spread = load.spread;
        let mut c = 0.0;
        if let Some(offset) = shared.a() {
            c += self.tables.flank_compliance_at(
                at.a_gear(),
                &load_points[0],
                &at_points[0],
                offset,
                spread,
            );
        }
        if let Some(offset) = shared.b() {
            c += self.tables.flank_compliance_at(
                GearId::Planet,
                &load_points[1],
                &at_points[1],
                offset,
                spread,
            );
        }
        c
    }
}
