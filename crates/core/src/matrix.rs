//! 2×2 helpers over `Scalar`, written without indexing.

use crate::{Scalar, Wheels};

/// `m · v` for a row-major 2×2 matrix, each row as `(m_i0·v_R + m_i1·v_L)`.
pub(crate) fn mat_vec<S: Scalar>(m: &[[S; 2]; 2], v: Wheels<S>) -> Wheels<S> {
    let [[a, b], [c, d]] = *m;
    Wheels::new(
        a.mul(v.right).add(b.mul(v.left)),
        c.mul(v.right).add(d.mul(v.left)),
    )
}

/// Element-wise `a + b`.
pub(crate) fn add<S: Scalar>(a: Wheels<S>, b: Wheels<S>) -> Wheels<S> {
    a.zip_with(b, S::add)
}

/// Element-wise `a − b`.
pub(crate) fn sub<S: Scalar>(a: Wheels<S>, b: Wheels<S>) -> Wheels<S> {
    a.zip_with(b, S::sub)
}

/// `k · v` for a scalar `k`.
pub(crate) fn scale<S: Scalar>(k: S, v: Wheels<S>) -> Wheels<S> {
    v.map(|x| k.mul(x))
}
