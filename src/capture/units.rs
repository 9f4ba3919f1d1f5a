//! The capture's units and up axis, read off its rest pose, and the change
//! of axes into the dataset's convention.
//!
//! The up axis is the one the head stands above the feet along (+Y or +Z;
//! anything else is refused). The unit is the one of centimetres, metres,
//! millimetres and inches that makes the dancer, from the top of the head to
//! the lowest foot point, 1.2 to 2.2 m tall; the ranges do not overlap, so
//! at most one fits.
//!
//! The output is the dataset's: centimetres, +Y up, and X negated. The
//! dataset's axes, taken with its left/right labels, are a mirror image of a
//! right-handed capture (see `retarget::Motion::from_dataset`, which negates
//! X to undo it), so a right-handed Y-up capture keeps Y and Z and negates
//! X; a Z-up one is first turned onto Y-up (Y ← Z, Z ← −Y, the turn that
//! keeps X), which takes a dancer facing −Y (Blender's front) to facing +Z.

use glam::{DMat3, DVec3};

/// Shortest and tallest dancer accepted, metres.
pub const HEIGHT_RANGE: (f64, f64) = (1.2, 2.2);

/// The largest angle, in degrees, the head-above-feet direction may make
/// with the up axis.
const MAX_TILT_DEGREES: f64 = 45.0;

/// The axis that points up in the file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Up {
    /// +Y up.
    Y,
    /// +Z up.
    Z,
}

impl Up {
    /// "Y" or "Z".
    pub fn name(self) -> &'static str {
        match self {
            Up::Y => "Y",
            Up::Z => "Z",
        }
    }
}

/// A length unit of the file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LengthUnit {
    /// Centimetres.
    Cm,
    /// Metres.
    M,
    /// Millimetres.
    Mm,
    /// Inches.
    Inch,
    /// The CMU library's BVH unit: an inch divided by 0.45 (5.644 cm), as
    /// its widely used BVH conversion scaled it. Tried only for CMU
    /// skeletons.
    Cmu,
}

impl LengthUnit {
    /// The units tried for every skeleton.
    pub const ALL: [LengthUnit; 4] = [
        LengthUnit::Cm,
        LengthUnit::M,
        LengthUnit::Mm,
        LengthUnit::Inch,
    ];

    /// Centimetres per unit.
    pub fn cm(self) -> f64 {
        match self {
            LengthUnit::Cm => 1.0,
            LengthUnit::M => 100.0,
            LengthUnit::Mm => 0.1,
            LengthUnit::Inch => 2.54,
            LengthUnit::Cmu => 2.54 / 0.45,
        }
    }

    /// "cm", "m", "mm" or "in".
    pub fn name(self) -> &'static str {
        match self {
            LengthUnit::Cm => "cm",
            LengthUnit::M => "m",
            LengthUnit::Mm => "mm",
            LengthUnit::Inch => "in",
            LengthUnit::Cmu => "CMU (in / 0.45)",
        }
    }
}

/// How the file's numbers become the dataset's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Convention {
    /// The file's up axis.
    pub up: Up,
    /// The file's unit.
    pub unit: LengthUnit,
    /// The dancer's height in the rest pose, metres.
    pub height_m: f64,
    /// The change of axes, file to dataset (orthogonal, a mirror).
    pub axes: DMat3,
}

impl Convention {
    /// A file position in the dataset's centimetres and axes.
    pub fn point(&self, p: DVec3) -> DVec3 {
        self.axes * p * self.unit.cm()
    }

    /// A rotation (as a matrix in the file's axes) in the dataset's axes.
    pub fn rotation(&self, r: DMat3) -> DMat3 {
        self.axes * r * self.axes.transpose()
    }
}

/// Why no convention fits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Mismatch {
    /// The head is above the feet along this direction, not +Y or +Z.
    Up([f32; 3]),
    /// The dancer is this tall in file units, in no unit 1.2 to 2.2 m.
    Height(f32),
}

/// The file's convention from the rest pose: the top of the head and every
/// foot point (ankles, toes), in file units; `extra` are units tried after
/// [`LengthUnit::ALL`] (the CMU unit for CMU skeletons).
pub fn detect(
    head_top: DVec3,
    feet: &[DVec3],
    extra: &[LengthUnit],
) -> Result<Convention, Mismatch> {
    let n = feet.len().max(1) as f64;
    let feet_mid = feet.iter().copied().sum::<DVec3>() / n;
    let dir = (head_top - feet_mid).normalize_or_zero();
    let cos = MAX_TILT_DEGREES.to_radians().cos();
    let up = if dir.y >= cos {
        Up::Y
    } else if dir.z >= cos {
        Up::Z
    } else {
        return Err(Mismatch::Up(dir.as_vec3().to_array()));
    };
    let axis = match up {
        Up::Y => 1,
        Up::Z => 2,
    };
    let lowest = feet.iter().map(|p| p[axis]).fold(f64::INFINITY, f64::min);
    let height = head_top[axis] - lowest;
    let unit = LengthUnit::ALL
        .iter()
        .chain(extra)
        .copied()
        .find(|u| {
            let m = height * u.cm() / 100.0;
            (HEIGHT_RANGE.0..=HEIGHT_RANGE.1).contains(&m)
        })
        .ok_or(Mismatch::Height(height as f32))?;
    let axes = match up {
        Up::Y => DMat3::from_diagonal(DVec3::new(-1.0, 1.0, 1.0)),
        // (x, y, z) -> (-x, z, -y).
        Up::Z => DMat3::from_cols(DVec3::NEG_X, DVec3::NEG_Z, DVec3::Y),
    };
    Ok(Convention {
        up,
        unit,
        height_m: height * unit.cm() / 100.0,
        axes,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn units_and_axes() {
        let c = detect(
            DVec3::new(0.0, 170.0, 0.0),
            &[DVec3::new(10.0, 5.0, 0.0), DVec3::ZERO],
            &[],
        )
        .unwrap();
        assert_eq!((c.up, c.unit), (Up::Y, LengthUnit::Cm));
        assert!((c.height_m - 1.7).abs() < 1e-9);
        let c = detect(DVec3::new(0.0, 0.0, 1.7), &[DVec3::ZERO], &[]).unwrap();
        assert_eq!((c.up, c.unit), (Up::Z, LengthUnit::M));
        assert_eq!(
            c.point(DVec3::new(1.0, 2.0, 3.0)),
            DVec3::new(-100.0, 300.0, -200.0)
        );
        let c = detect(DVec3::new(0.0, 67.0, 0.0), &[DVec3::ZERO], &[]).unwrap();
        assert_eq!(c.unit, LengthUnit::Inch);
        let c = detect(DVec3::new(0.0, 1750.0, 0.0), &[DVec3::ZERO], &[]).unwrap();
        assert_eq!(c.unit, LengthUnit::Mm);
        // A CMU dancer is some 31 units tall: in no common unit, but in CMU's.
        let cmu = DVec3::new(0.0, 31.0, 0.0);
        assert_eq!(
            detect(cmu, &[DVec3::ZERO], &[]),
            Err(Mismatch::Height(31.0))
        );
        let c = detect(cmu, &[DVec3::ZERO], &[LengthUnit::Cmu]).unwrap();
        assert_eq!(c.unit, LengthUnit::Cmu);
        assert!((c.height_m - 1.7497).abs() < 1e-3);
        assert_eq!(
            detect(DVec3::new(0.0, 3500.0, 0.0), &[DVec3::ZERO], &[]),
            Err(Mismatch::Height(3500.0))
        );
        assert!(matches!(
            detect(DVec3::new(170.0, 0.0, 0.0), &[DVec3::ZERO], &[]),
            Err(Mismatch::Up(_))
        ));
        assert!(matches!(
            detect(DVec3::new(0.0, -170.0, 0.0), &[DVec3::ZERO], &[]),
            Err(Mismatch::Up(_))
        ));
    }

    #[test]
    fn the_change_of_axes_is_a_mirror_that_keeps_rotations_proper() {
        for up in [DVec3::Y, DVec3::Z] {
            let c = detect(up * 170.0, &[DVec3::ZERO], &[]).unwrap();
            assert!((c.axes.determinant() + 1.0).abs() < 1e-12);
            let r = DMat3::from_rotation_x(0.3) * DMat3::from_rotation_z(1.1);
            assert!((c.rotation(r).determinant() - 1.0).abs() < 1e-12);
        }
    }
}
