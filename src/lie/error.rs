use core::fmt;

/// Why a matrix was rejected by a checked constructor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum GeometryError {
    /// An entry is NaN or infinite.
    NonFinite,
    /// `‖RᵀR − I‖_F` exceeds the tolerance; carries the measured deviation.
    NotOrthogonal {
        /// Measured `‖RᵀR − I‖_F`.
        deviation: f64,
    },
    /// `det R < 0` (a reflection, not a rotation); carries the determinant.
    Reflection {
        /// Measured determinant.
        det: f64,
    },
    /// The last row of a homogeneous matrix is not exactly `[0 0 0 1]`.
    BadLastRow,
    /// The matrix has rank ≤ 1 (or its SVD failed), so it has no unique
    /// nearest rotation.
    RankDeficient,
}

impl fmt::Display for GeometryError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NonFinite => write!(f, "matrix has a NaN or infinite entry"),
            Self::NotOrthogonal { deviation } => {
                write!(f, "matrix is not orthogonal: ‖RᵀR − I‖_F = {deviation:e}")
            }
            Self::Reflection { det } => write!(f, "matrix is a reflection: det = {det}"),
            Self::BadLastRow => write!(f, "last row of a homogeneous matrix is not [0 0 0 1]"),
            Self::RankDeficient => {
                write!(f, "matrix is rank-deficient: no unique nearest rotation")
            }
        }
    }
}

#[cfg(feature = "std")]
impl std::error::Error for GeometryError {}
