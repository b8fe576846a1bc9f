//! The start pose of a design: planar two-link inverse kinematics (stage2-jump.md §5.2) for both
//! legs. Pure geometry; the simulation takes the angles from here, and design validation asks
//! the same function, so that a design that validates always has a start pose.

/// The start pose cannot be reached: the target is farther than l1 + l2 or nearer than
/// |l1 − l2| to the hip.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("target ({x}, {z}) is beyond links {l1} and {l2} (cos q2 = {cos_q2})")]
pub struct OutOfReach {
    /// Target x relative to the hip \[m\].
    pub x: f64,
    /// Target z relative to the hip \[m\].
    pub z: f64,
    /// Upper link \[m\].
    pub l1: f64,
    /// Lower link \[m\].
    pub l2: f64,
    /// The law-of-cosines value that left [−1, 1].
    pub cos_q2: f64,
}

/// Hip and knee angles that put the tip at (x, z) relative to the hip, with elbow sign `elbow`
/// (+1 or −1), angles measured from +x about −y as in the reference layout.
pub(crate) fn two_link_ik(
    x: f64,
    z: f64,
    l1: f64,
    l2: f64,
    elbow: f64,
) -> Result<(f64, f64), OutOfReach> {
    let d = (x * x + z * z - l1 * l1 - l2 * l2) / (2.0 * l1 * l2);
    if d.abs() > 1.0 {
        return Err(OutOfReach {
            x,
            z,
            l1,
            l2,
            cos_q2: d,
        });
    }
    let q2 = (elbow * (1.0 - d * d).sqrt()).atan2(d);
    let q1 = z.atan2(x) - (l2 * q2.sin()).atan2(l1 + l2 * q2.cos());
    Ok((q1, q2))
}

/// Initial joint angles [q1_l, q2_l, q1_r, q2_r]: both tips directly below the base centre at
/// depth z0 (the clipped start height), knees outward (left elbow +1, right −1).
pub(crate) fn initial_pose(l1: f64, l2: f64, l3: f64, z0: f64) -> Result<[f64; 4], OutOfReach> {
    let h = l3 / 2.0;
    let (q1l, q2l) = two_link_ik(h, -z0, l1, l2, 1.0)?;
    let (q1r, q2r) = two_link_ik(-h, -z0, l1, l2, -1.0)?;
    Ok([q1l, q2l, q1r, q2r])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ik_check_values() {
        // stage2-jump.md §5.5.
        let q = initial_pose(0.297, 0.302, 0.125, 0.3000163232768618).unwrap();
        let expect = [
            -2.413223006306,
            2.06758349012737,
            -0.728369647283794,
            -2.06758349012737,
        ];
        for (got, want) in q.iter().zip(expect) {
            assert!((got - want).abs() < 1e-12, "{got} vs {want}");
        }
    }

    #[test]
    fn ik_out_of_reach_is_an_error() {
        let e = two_link_ik(0.0, -1.0, 0.3, 0.3, 1.0).unwrap_err();
        // cos q2 = (1 − 0.09 − 0.09)/(2·0.09) = 0.82/0.18.
        assert!((e.cos_q2 - 0.82 / 0.18).abs() < 1e-12, "{e}");
    }
}
