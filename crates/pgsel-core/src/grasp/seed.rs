//! The seed of a grasp's IK restarts (`docs/method.md#ik-tracking`): a stable hash of
//! the grasp's pose and width, never of its position in the list, so that reordering the
//! grasps reorders the report and changes nothing else.
use crate::math::Real;
use crate::spatial::Se3;

const FNV_OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
const FNV_PRIME: u64 = 0x0000_0100_0000_01b3;

/// FNV-1a (64 bit) of `bytes`, continuing from `h`.
fn fnv1a(mut h: u64, bytes: &[u8]) -> u64 {
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(FNV_PRIME);
    }
    h
}

/// The restart seed of the grasp `T_CG = t_cg` with gripper opening `width`: FNV-1a
/// (64 bit) over the little-endian bit patterns of the rotation's nine entries (column
/// by column), the translation's three, then a tag byte and the width's bits (tag 0 and
/// nothing for no width). The same on every machine and in every release that keeps this
/// definition; grasps with the same pose and width get the same seed.
pub fn restart_seed(t_cg: &Se3, width: Option<Real>) -> u64 {
    let mut h = FNV_OFFSET;
    for x in t_cg.rot.iter().chain(t_cg.trans.iter()) {
        h = fnv1a(h, &x.to_bits().to_le_bytes());
    }
    match width {
        Some(w) => {
            h = fnv1a(h, &[1]);
            fnv1a(h, &w.to_bits().to_le_bytes())
        }
        None => fnv1a(h, &[0]),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{Mat3, Vec3};

    #[test]
    fn fnv1a_matches_the_reference_values() {
        // The published FNV-1a 64 test vectors.
        assert_eq!(fnv1a(FNV_OFFSET, b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a(FNV_OFFSET, b"a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(fnv1a(FNV_OFFSET, b"foobar"), 0x8594_4171_f739_67e8);
    }

    #[test]
    fn the_seed_depends_on_every_part_of_the_pose_and_the_width() {
        let base = Se3::new(Mat3::identity(), Vec3::new(0.1, -0.2, 0.3));
        let s = restart_seed(&base, None);
        assert_eq!(
            s,
            restart_seed(&Se3::new(Mat3::identity(), Vec3::new(0.1, -0.2, 0.3)), None)
        );
        let mut moved = base;
        moved.trans.z = 0.3000000000000001;
        assert_ne!(s, restart_seed(&moved, None));
        let mut turned = base;
        turned.rot[(0, 1)] = 1e-17;
        assert_ne!(s, restart_seed(&turned, None));
        assert_ne!(s, restart_seed(&base, Some(0.04)));
        assert_ne!(
            restart_seed(&base, Some(0.04)),
            restart_seed(&base, Some(0.05))
        );
        // A width of +0 is not the same as no width.
        assert_ne!(s, restart_seed(&base, Some(0.0)));
    }
}
