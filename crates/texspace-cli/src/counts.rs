//! One definition of the triangle counts, printed the same by every
//! command (`frames`, `stats`, `demo`, the glTF writer path).
//!
//! * The status parts are exclusive and add up to the total: ok,
//!   degenerate positions only (status 1), degenerate UVs only (2), both
//!   (3), non-finite input (4), out of range (8).
//! * Mirrored: `Δ < 0` (Eq. 13) among the ok triangles, on the texture
//!   coordinates the frames were computed on.
//! * Degeneracy is decided at the working precision (a relative threshold
//!   of 64 ε: 7.6e-6 in f32, 1.4e-14 in f64), so a sliver can be degenerate
//!   in f32 and ok in f64: every line says which precision it counts in.

use texspace::{Status, Summary};

/// The counts of one batch.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Counts {
    pub triangles: usize,
    pub ok: usize,
    pub positions_only: usize,
    pub uvs_only: usize,
    pub both: usize,
    pub non_finite: usize,
    pub out_of_range: usize,
    pub mirrored: usize,
}

impl Counts {
    /// From per-triangle statuses and `Δ < 0` flags (the flag of a
    /// triangle that is not ok is ignored).
    pub fn from_statuses(it: impl IntoIterator<Item = (Status, bool)>) -> Counts {
        let mut c = Counts::default();
        for (s, mirrored) in it {
            c.triangles += 1;
            match s.0 {
                0 => {
                    c.ok += 1;
                    c.mirrored += mirrored as usize;
                }
                1 => c.positions_only += 1,
                2 => c.uvs_only += 1,
                3 => c.both += 1,
                4 => c.non_finite += 1,
                _ => c.out_of_range += 1,
            }
        }
        c
    }

    /// The counts of two parts of a mesh together.
    pub fn merge(&self, o: &Counts) -> Counts {
        Counts {
            triangles: self.triangles + o.triangles,
            ok: self.ok + o.ok,
            positions_only: self.positions_only + o.positions_only,
            uvs_only: self.uvs_only + o.uvs_only,
            both: self.both + o.both,
            non_finite: self.non_finite + o.non_finite,
            out_of_range: self.out_of_range + o.out_of_range,
            mirrored: self.mirrored + o.mirrored,
        }
    }

    /// From the core's [`Summary`], whose `degenerate_positions` and
    /// `degenerate_uvs` both include status 3.
    pub fn from_summary(s: &Summary) -> Counts {
        let degenerate = s.triangles.saturating_sub(s.ok + s.non_finite + s.out_of_range);
        let both = (s.degenerate_positions + s.degenerate_uvs).saturating_sub(degenerate);
        Counts {
            triangles: s.triangles,
            ok: s.ok,
            positions_only: s.degenerate_positions.saturating_sub(both),
            uvs_only: s.degenerate_uvs.saturating_sub(both),
            both,
            non_finite: s.non_finite,
            out_of_range: s.out_of_range,
            mirrored: s.mirrored,
        }
    }

    /// The one-line form, with the precision the statuses were decided in.
    pub fn line(&self, precision: &str) -> String {
        format!(
            "{} triangles: {} ok, {} degenerate positions only, {} degenerate uvs only, {} both, {} non-finite, {} out of range; {} mirrored (Δ < 0 among the ok) [exclusive parts adding up to {}; decided in {precision}]",
            self.triangles, self.ok, self.positions_only, self.uvs_only, self.both, self.non_finite, self.out_of_range, self.mirrored, self.triangles
        )
    }
}
