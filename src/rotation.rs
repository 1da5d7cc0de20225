//! The nearest rotation to a matrix that is one up to the few ulps a printed matrix loses.

use nalgebra::{Matrix3, Rotation3, UnitQuaternion};

/// The rotation nearest `r` (in the Frobenius norm), for an `r` already checked to be close to
/// one; a matrix orthonormal to rounding is returned as it is. The matrix's own quaternion starts the iteration, so a half turn converges in a step
/// or two where a start from the identity takes thousands.
pub fn nearest(r: &Matrix3<f64>) -> Rotation3<f64> {
    // a matrix orthonormal to rounding is its own nearest rotation, kept exactly
    if (r.transpose() * r - Matrix3::identity()).abs().max() <= 4.0 * f64::EPSILON
        && r.determinant() > 0.0
    {
        return Rotation3::from_matrix_unchecked(*r);
    }
    let start = UnitQuaternion::from_quaternion(
        UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(*r)).into_inner(),
    );
    Rotation3::from_matrix_eps(r, f64::EPSILON, 16, start.to_rotation_matrix())
}
