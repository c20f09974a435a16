//! A pair of per-wheel values (index 0 = right, 1 = left).

/// One value per wheel of a differential drive. Array order is `[right, left]`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Wheels<T> {
    /// Right wheel (index 0).
    pub right: T,
    /// Left wheel (index 1).
    pub left: T,
}

impl<T> Wheels<T> {
    /// Both wheels from their values.
    pub const fn new(right: T, left: T) -> Self {
        Self { right, left }
    }

    /// Applies `f` to each wheel (right first).
    pub fn map<U>(self, mut f: impl FnMut(T) -> U) -> Wheels<U> {
        let right = f(self.right);
        Wheels::new(right, f(self.left))
    }

    /// Combines two pairs wheel by wheel (right first).
    pub fn zip_with<U, V>(self, other: Wheels<U>, mut f: impl FnMut(T, U) -> V) -> Wheels<V> {
        let right = f(self.right, other.right);
        Wheels::new(right, f(self.left, other.left))
    }

    /// `[right, left]`.
    pub fn into_array(self) -> [T; 2] {
        [self.right, self.left]
    }
}

impl<T: Copy> Wheels<T> {
    /// The same value on both wheels.
    pub const fn splat(value: T) -> Self {
        Self::new(value, value)
    }
}

impl<T> From<[T; 2]> for Wheels<T> {
    /// From `[right, left]`.
    fn from([right, left]: [T; 2]) -> Self {
        Self::new(right, left)
    }
}

impl<T> From<Wheels<T>> for [T; 2] {
    /// To `[right, left]`.
    fn from(w: Wheels<T>) -> Self {
        w.into_array()
    }
}
