//! Fillet stresses of one gear in a step (an output stage's scratch): the superposition of
//! the FE tables' stress blocks over the step's loads, searched with bounds so that only the
//! rows that can hold a gear's extremes are summed.

use super::kernels;
use super::outputs::{GearStress, StressExtreme};
use crate::fe::tables::{Flank, FlankPoint, GearId, Tables};

/// One load on a gear's fillets: the first tooth its table blocks reach (the loaded tooth less
/// [`crate::fe::tables::NEIGHBOURS`]), the block of its lower roll sample (the upper is the
/// next) and the blend's weights, force / face width included.
#[derive(Debug, Clone, Copy)]
struct FilletLoad {
    first: usize,
    block: usize,
    a: f64,
    b: f64,
}

/// Teeth a fillet stress block reaches (the loaded one and its neighbours on each side).
const FILLET_SPAN: usize = (2 * crate::fe::tables::NEIGHBOURS + 1) as usize;

/// Fillet principal stress of one gear in a step, at every sampled fillet point of the loaded
/// teeth and their neighbours (layout [tooth][side][point]): each row (tooth, side) is the sum,
/// in load order, of a·lo + b·hi over the loads that reach the tooth (a, b ≥ 0, the blend of
/// the two roll samples about the load). Each load also adds a·max + b·max of its table rows
/// to an upper bound of the row's values (a·min + b·min to a lower bound), so that
/// [`FilletField::extremes`] sums point by point only the rows that can hold the gear's
/// largest tensile or compressive stress: the same sums, the same extremes, to the bit.
#[derive(Debug, Clone)]
pub(super) struct FilletField {
    gear: GearId,
    teeth: usize,
    points: usize,
    /// Per table block and block row (tooth offset k and side s at k·2 + s): the largest and
    /// the smallest of its samples [Pa/N over the face width].
    row_extremes: Vec<[f64; 2]>,
    /// The largest magnitude of any sample.
    largest: f64,
    loads: Vec<FilletLoad>,
    /// Σ (a + b) over the loads: every term summed into a row is at most `largest` times it.
    weight: f64,
    /// Per row (tooth·2 + side) of the touched teeth: upper and lower bound of its values.
    bounds: Vec<[f64; 2]>,
    dirty: Vec<bool>,
    touched: Vec<usize>,
    /// Per row (tooth·2 + side): its (max, min) once summed in this step.
    summed: Vec<Option<(f64, f64)>>,
    row: Vec<f64>,
}

impl FilletField {
    pub(super) fn new(gear: GearId, tables: &Tables, teeth: usize, loads: usize) -> FilletField {
        let t = tables.gear(gear);
        let points = t.fillet_t.len();
        let blocks = t.fillet_stress_blocks();
        let rows = blocks * 2 * FILLET_SPAN;
        let mut row_extremes = Vec::with_capacity(rows);
        let mut largest = 0.0_f64;
        for block in 0..blocks {
            for row in t.fillet_stress_block_at(block).chunks_exact(points) {
                row_extremes.push([
                    row.iter().copied().fold(f64::MIN, f64::max),
                    row.iter().copied().fold(f64::MAX, f64::min),
                ]);
                largest = row.iter().fold(largest, |m, v| m.max(v.abs()));
            }
        }
        FilletField {
            gear,
            teeth,
            points,
            row_extremes,
            largest,
            loads: Vec::with_capacity(loads),
            weight: 0.0,
            bounds: vec![[0.0; 2]; 2 * teeth],
            dirty: vec![false; teeth],
            touched: Vec::with_capacity(teeth),
            summed: vec![None; 2 * teeth],
            row: vec![0.0; points],
        }
    }

    pub(super) fn clear(&mut self) {
        for &t in &self.touched {
            self.dirty[t] = false;
        }
        self.touched.clear();
        self.loads.clear();
        self.weight = 0.0;
    }

    /// Adds the stresses of `force` [N] at `load` on `tooth` to that tooth and its neighbours.
    pub(super) fn add(&mut self, tables: &Tables, tooth: usize, load: FlankPoint, force: f64) {
        let gear = tables.gear(self.gear);
        let (block, w) = gear.fillet_stress_block_index(load);
        let scale = force / gear.face_width;
        let (a, b) = (scale * (1.0 - w), scale * w);
        let neighbours = crate::fe::tables::NEIGHBOURS;
        let first = (tooth as i64 - neighbours).rem_euclid(self.teeth as i64) as usize;
        self.loads.push(FilletLoad { first, block, a, b });
        self.weight += a + b;
        // Each row's bounds take the blend of its block rows' extremes.
        let rows = 2 * FILLET_SPAN;
        let (lo, hi) = (
            &self.row_extremes[block * rows..(block + 1) * rows],
            &self.row_extremes[(block + 1) * rows..(block + 2) * rows],
        );
        let mut t = first;
        for k in 0..FILLET_SPAN {
            if !self.dirty[t] {
                self.dirty[t] = true;
                self.touched.push(t);
                self.bounds[2 * t] = [0.0; 2];
                self.bounds[2 * t + 1] = [0.0; 2];
            }
            for s in 0..2 {
                let (l, h, bound) = (lo[2 * k + s], hi[2 * k + s], &mut self.bounds[2 * t + s]);
                bound[0] += a * l[0] + b * h[0];
                bound[1] += a * l[1] + b * h[1];
            }
            t += 1;
            if t == self.teeth {
                t = 0;
            }
        }
    }

    /// The (max, min) of row `r` (tooth·2 + side), summed point by point once: every load
    /// that reaches the tooth, in load order, as superposing them all would.
    fn summed_row(&mut self, tables: &Tables, r: usize) -> (f64, f64) {
        if let Some(v) = self.summed[r] {
            return v;
        }
        let (tooth, s) = (r / 2, r % 2);
        let gear = tables.gear(self.gear);
        let nf = self.points;
        self.row.fill(0.0);
        for load in &self.loads {
            let d = if tooth >= load.first {
                tooth - load.first
            } else {
                tooth + self.teeth - load.first
            };
            // The tooth is row k = d of the block (and d + z, … on a gear of fewer teeth than
            // the block reaches, where a block wraps onto the same tooth).
            for k in (d..FILLET_SPAN).step_by(self.teeth) {
                let at = (2 * k + s) * nf;
                let lo = &gear.fillet_stress_block_at(load.block)[at..at + nf];
                let hi = &gear.fillet_stress_block_at(load.block + 1)[at..at + nf];
                kernels::add_blend(&mut self.row, lo, hi, load.a, load.b);
            }
        }
        let v = kernels::max_min(&self.row);
        self.summed[r] = Some(v);
        v
    }

    /// The largest tensile and compressive stress and where they are: the first row (in the
    /// order the teeth were touched, positive side first) that holds each, as a scan of
    /// every row would give. A row whose bound (widened by far more than the round-off of the
    /// sums, `margin`) cannot reach the largest value already found is not summed: it cannot
    /// hold it.
    pub(super) fn extremes(&mut self, tables: &Tables) -> GearStress {
        let mut out = GearStress::default();
        if self.touched.is_empty() {
            return out;
        }
        let margin = 1e-9 * self.largest * self.weight;
        // Seeds: the rows of the largest upper and the smallest lower bound; the extremes
        // are at least as far out as their values.
        let (mut top, mut bottom) = (f64::NEG_INFINITY, f64::INFINITY);
        let (mut seed_hi, mut seed_lo) = (0, 0);
        for &t in &self.touched {
            for r in 2 * t..2 * t + 2 {
                self.summed[r] = None;
                let [upper, lower] = self.bounds[r];
                if upper > top {
                    (top, seed_hi) = (upper, r);
                }
                if lower < bottom {
                    (bottom, seed_lo) = (lower, r);
                }
            }
        }
        // The default (0 at tooth 0) stands unless a row goes beyond 0.
        let floor = self.summed_row(tables, seed_hi).0.max(0.0) - margin;
        let ceiling = self.summed_row(tables, seed_lo).1.min(0.0) + margin;
        for j in 0..self.touched.len() {
            let tooth = self.touched[j];
            for (s, flank) in Flank::BOTH.into_iter().enumerate() {
                let r = 2 * tooth + s;
                let [upper, lower] = self.bounds[r];
                if upper < floor && lower > ceiling {
                    continue;
                }
                let (max, min) = self.summed_row(tables, r);
                if max > out.max_tensile.value {
                    out.max_tensile = StressExtreme {
                        value: max,
                        tooth,
                        flank,
                    };
                }
                if min < out.max_compressive.value {
                    out.max_compressive = StressExtreme {
                        value: min,
                        tooth,
                        flank,
                    };
                }
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::GearboxConfig;
    use crate::geometry::GearSet;

    /// TEST GOAL: the fillet field's bounded search finds the same extremes, to the bit and
    /// at the same tooth and flank, as superposing every load on every tooth and scanning every
    /// row (the model's method before the bounds). Reference: that full superposition, written
    /// out here from the tables' blocks; 2000 random load sets on each gear of the 4-planet
    /// preset (1 to 12 loads, any tooth, flank and roll, forces 0–20 kN), exact equality.
    #[test]
    fn fillet_extremes_match_the_full_superposition() {
        let cfg = GearboxConfig::from_yaml_str(crate::config::OH58_4PLANET_YAML).unwrap();
        let set = GearSet::new(&cfg).unwrap();
        let (tables, _) =
            crate::fe::cache::load_or_compute(&cfg, &set, &crate::fe::cache::default_dir())
                .unwrap();
        let mut seed = 0x2545f4914f6cdd1du64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for (gear, teeth) in [
            (GearId::Sun, set.sun.teeth),
            (GearId::Ring, set.ring.teeth),
            (GearId::Planet, set.planet.teeth),
        ] {
            let t = tables.gear(gear);
            let nf = t.fillet_t.len();
            let (r0, r1) = (t.roll[0], t.roll[t.roll.len() - 1]);
            let mut field = FilletField::new(gear, &tables, teeth, 12);
            for _ in 0..2000 {
                field.clear();
                let mut full = vec![0.0; teeth * 2 * nf];
                let mut touched: Vec<usize> = Vec::new();
                let loads = 1 + (next() * 12.0) as usize;
                for _ in 0..loads {
                    let tooth = ((next() * teeth as f64) as usize).min(teeth - 1);
                    let point = FlankPoint {
                        flank: Flank::BOTH[usize::from(next() < 0.5)],
                        roll: r0 + (r1 - r0) * (1.1 * next() - 0.05),
                    };
                    let force = 2e4 * next();
                    field.add(&tables, tooth, point, force);
                    let (lo, hi, w) = t.fillet_stress_block(point);
                    let (a, b) = (force / t.face_width * (1.0 - w), force / t.face_width * w);
                    for k in 0..FILLET_SPAN {
                        let tt = (tooth + teeth + k - 2) % teeth;
                        if !touched.contains(&tt) {
                            touched.push(tt);
                        }
                        for j in 0..2 * nf {
                            full[tt * 2 * nf + j] +=
                                a * lo[k * 2 * nf + j] + b * hi[k * 2 * nf + j];
                        }
                    }
                }
                let mut want = GearStress::default();
                for &tooth in &touched {
                    for (s, flank) in Flank::BOTH.into_iter().enumerate() {
                        for &v in &full[(tooth * 2 + s) * nf..(tooth * 2 + s + 1) * nf] {
                            if v > want.max_tensile.value {
                                want.max_tensile = StressExtreme {
                                    value: v,
                                    tooth,
                                    flank,
                                };
                            }
                        }
                        let row = &full[(tooth * 2 + s) * nf..(tooth * 2 + s + 1) * nf];
                        let min = row.iter().copied().fold(f64::MAX, f64::min);
                        if min < want.max_compressive.value {
                            want.max_compressive = StressExtreme {
                                value: min,
                                tooth,
                                flank,
                            };
                        }
                    }
                }
                let got = field.extremes(&tables);
                assert_eq!(got, want, "{gear:?}, {loads} loads");
            }
        }
    }
}
