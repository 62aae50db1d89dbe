//! Per-vertex tangent frames from a file's own tangents (glTF TANGENT), for
//! shading a tangent-space normal map exactly as a glTF viewer does.
//!
//! glTF 2.0 (§3.7.2.1, mesh attributes): the bitangent is
//! `B = cross(N, T.xyz) · T.w`, and the normal texture's channels are
//! `(T, B, N)` components (green along `B`). With TANGENTs computed on
//! glTF's texture coordinates in its convention (MikkTSpace on `(u, 1 − v)`,
//! which is `(u, v)` with `v` up), `B` points up the image, so the frame
//! `[T; B; N]` carries a world direction `L` to `(T·L, B·L, N·L)` in the
//! same `(u right, v up the image, w out)` axes as [`crate::NormalMapped`]'s
//! normals. Pass the frames as [`crate::FrameSource::PerVertex`]: they are
//! interpolated per sample and the light is normalised after the product,
//! as a vertex-to-fragment TBN is.

use crate::math::{dot32, norm32};

/// Why a vertex has no usable tangent frame.
#[derive(Clone, Debug, PartialEq)]
pub struct TangentFrameError {
    /// The vertex.
    pub vertex: usize,
    /// What is wrong with it.
    pub message: String,
}

/// `[T; B; N]` per vertex: `T = normalise(tangent.xyz)`, `N = normalise(normal)`,
/// `B = cross(N, T) · sign(tangent.w)` (glTF's bitangent). Rows are unit.
///
/// Errors (the first vertex): lengths differ; a normal or tangent that is not
/// finite or is zero; `w` zero or not finite; a tangent parallel to the normal.
pub fn gltf_tangent_frames(normals: &[[f32; 3]], tangents: &[[f32; 4]]) -> Result<Vec<[[f32; 3]; 3]>, TangentFrameError> {
    if normals.len() != tangents.len() {
        return Err(TangentFrameError { vertex: normals.len().min(tangents.len()), message: format!("{} normals but {} tangents", normals.len(), tangents.len()) });
    }
    normals
        .iter()
        .zip(tangents)
        .enumerate()
        .map(|(vertex, (n, t))| {
            let err = |message: String| TangentFrameError { vertex, message };
            if !n.iter().chain(t).all(|c| c.is_finite()) {
                return Err(err(format!("normal {n:?} or tangent {t:?} is not finite")));
            }
            let nn = norm32(*n);
            let tt = norm32([t[0], t[1], t[2]]);
            if nn == [0.0; 3] || tt == [0.0; 3] {
                return Err(err(format!("normal {n:?} or tangent {t:?} is zero")));
            }
            if t[3] == 0.0 {
                return Err(err(format!("tangent {t:?} has w = 0 (glTF requires +1 or -1)")));
            }
            let w = t[3].signum();
            let c = [nn[1] * tt[2] - nn[2] * tt[1], nn[2] * tt[0] - nn[0] * tt[2], nn[0] * tt[1] - nn[1] * tt[0]];
            if dot32(c, c) < 1e-8 {
                return Err(err(format!("tangent {t:?} is parallel to the normal {n:?}")));
            }
            let b = norm32(c.map(|x| x * w));
            Ok([tt, b, nn])
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bitangent_is_cross_n_t_times_w() {
        let f = gltf_tangent_frames(&[[0.0, 0.0, 2.0]; 2], &[[3.0, 0.0, 0.0, 1.0], [1.0, 0.0, 0.0, -1.0]]).unwrap();
        assert_eq!(f[0], [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]);
        assert_eq!(f[1][1], [0.0, -1.0, 0.0]);
    }

    #[test]
    fn bad_vertices_are_named() {
        let n = [[0.0, 0.0, 1.0]; 3];
        let bad = [([1.0, 0.0, 0.0, 0.0], "w = 0"), ([0.0, 0.0, 1.0, 1.0], "parallel"), ([f32::NAN, 0.0, 0.0, 1.0], "not finite")];
        for (t, what) in bad {
            let e = gltf_tangent_frames(&n, &[[1.0, 0.0, 0.0, 1.0], [1.0, 0.0, 0.0, 1.0], t]).unwrap_err();
            assert_eq!(e.vertex, 2);
            assert!(e.message.contains(what), "{}", e.message);
        }
    }
}
