//! glam's `DVec2`, `DVec3`, `DQuat` and `DMat3` over lanes: every operation the step uses,
//! each written in glam's own order of operations (`glam::f64`), so that a lane's value is
//! glam's to the bit.

use std::ops::{Add, AddAssign, Mul, Neg, Sub};

use glam::{DMat3, DQuat, DVec2, DVec3};

use super::lanes::{B, L};

/// A 3-vector of lanes.
#[derive(Clone, Copy, Debug)]
pub struct V3<const N: usize> {
    pub x: L<N>,
    pub y: L<N>,
    pub z: L<N>,
}

/// A 2-vector of lanes.
#[derive(Clone, Copy, Debug)]
pub struct V2<const N: usize> {
    pub x: L<N>,
    pub y: L<N>,
}

/// A quaternion of lanes.
#[derive(Clone, Copy, Debug)]
pub struct Q<const N: usize> {
    pub x: L<N>,
    pub y: L<N>,
    pub z: L<N>,
    pub w: L<N>,
}

/// A 3x3 matrix of lanes, by columns as glam's.
#[derive(Clone, Copy, Debug)]
pub struct M3<const N: usize> {
    pub x_axis: V3<N>,
    pub y_axis: V3<N>,
    pub z_axis: V3<N>,
}

impl<const N: usize> V3<N> {
    pub const ZERO: V3<N> = V3 {
        x: L::ZERO,
        y: L::ZERO,
        z: L::ZERO,
    };

    #[inline(always)]
    pub fn new(x: L<N>, y: L<N>, z: L<N>) -> V3<N> {
        V3 { x, y, z }
    }

    /// Lane `j` of each component from `f(j)`.
    #[inline(always)]
    pub fn gather(f: impl Fn(usize) -> DVec3) -> V3<N> {
        let v: [DVec3; N] = std::array::from_fn(f);
        V3 {
            x: L(std::array::from_fn(|j| v[j].x)),
            y: L(std::array::from_fn(|j| v[j].y)),
            z: L(std::array::from_fn(|j| v[j].z)),
        }
    }

    /// Lane `j`.
    #[inline(always)]
    pub fn lane(&self, j: usize) -> DVec3 {
        DVec3::new(self.x.0[j], self.y.0[j], self.z.0[j])
    }

    /// `DVec3::dot`.
    #[inline(always)]
    pub fn dot(self, o: V3<N>) -> L<N> {
        (self.x * o.x) + (self.y * o.y) + (self.z * o.z)
    }

    /// `DVec3::cross`.
    #[inline(always)]
    pub fn cross(self, o: V3<N>) -> V3<N> {
        V3 {
            x: self.y * o.z - o.y * self.z,
            y: self.z * o.x - o.z * self.x,
            z: self.x * o.y - o.x * self.y,
        }
    }

    /// `DVec3::length`.
    #[inline(always)]
    pub fn length(self) -> L<N> {
        self.dot(self).sqrt()
    }

    /// `DVec3::truncate`.
    #[inline(always)]
    pub fn truncate(self) -> V2<N> {
        V2 {
            x: self.x,
            y: self.y,
        }
    }

    /// `a` in the lanes of `m`, else `b`, component by component.
    #[inline(always)]
    pub fn select(m: B<N>, a: V3<N>, b: V3<N>) -> V3<N> {
        V3 {
            x: m.select(a.x, b.x),
            y: m.select(a.y, b.y),
            z: m.select(a.z, b.z),
        }
    }
}

impl<const N: usize> Add for V3<N> {
    type Output = V3<N>;
    #[inline(always)]
    fn add(self, o: V3<N>) -> V3<N> {
        V3 {
            x: self.x + o.x,
            y: self.y + o.y,
            z: self.z + o.z,
        }
    }
}

impl<const N: usize> AddAssign for V3<N> {
    #[inline(always)]
    fn add_assign(&mut self, o: V3<N>) {
        *self = *self + o;
    }
}

impl<const N: usize> Sub for V3<N> {
    type Output = V3<N>;
    #[inline(always)]
    fn sub(self, o: V3<N>) -> V3<N> {
        V3 {
            x: self.x - o.x,
            y: self.y - o.y,
            z: self.z - o.z,
        }
    }
}

impl<const N: usize> Neg for V3<N> {
    type Output = V3<N>;
    #[inline(always)]
    fn neg(self) -> V3<N> {
        V3 {
            x: -self.x,
            y: -self.y,
            z: -self.z,
        }
    }
}

/// `DVec3 * f64`, lane by lane (`f64 * DVec3` is the same products).
impl<const N: usize> Mul<L<N>> for V3<N> {
    type Output = V3<N>;
    #[inline(always)]
    fn mul(self, k: L<N>) -> V3<N> {
        V3 {
            x: self.x * k,
            y: self.y * k,
            z: self.z * k,
        }
    }
}

/// `f64 * DVec3`.
impl<const N: usize> Mul<V3<N>> for L<N> {
    type Output = V3<N>;
    #[inline(always)]
    fn mul(self, v: V3<N>) -> V3<N> {
        V3 {
            x: self * v.x,
            y: self * v.y,
            z: self * v.z,
        }
    }
}

/// `f64 * DVec3` with one scalar for every lane.
impl<const N: usize> Mul<V3<N>> for f64 {
    type Output = V3<N>;
    #[inline(always)]
    fn mul(self, v: V3<N>) -> V3<N> {
        V3 {
            x: self * v.x,
            y: self * v.y,
            z: self * v.z,
        }
    }
}

impl<const N: usize> V2<N> {
    pub const ZERO: V2<N> = V2 {
        x: L::ZERO,
        y: L::ZERO,
    };

    #[inline(always)]
    pub fn new(x: L<N>, y: L<N>) -> V2<N> {
        V2 { x, y }
    }

    /// Lane `j` of each component from `f(j)`.
    #[inline(always)]
    pub fn gather(f: impl Fn(usize) -> DVec2) -> V2<N> {
        let v: [DVec2; N] = std::array::from_fn(f);
        V2 {
            x: L(std::array::from_fn(|j| v[j].x)),
            y: L(std::array::from_fn(|j| v[j].y)),
        }
    }

    /// Lane `j`.
    #[inline(always)]
    pub fn lane(&self, j: usize) -> DVec2 {
        DVec2::new(self.x.0[j], self.y.0[j])
    }

    /// `DVec2::length_squared`.
    #[inline(always)]
    pub fn length_squared(self) -> L<N> {
        (self.x * self.x) + (self.y * self.y)
    }

    /// `DVec2::length`.
    #[inline(always)]
    pub fn length(self) -> L<N> {
        self.length_squared().sqrt()
    }

    /// `a` in the lanes of `m`, else `b`.
    #[inline(always)]
    pub fn select(m: B<N>, a: V2<N>, b: V2<N>) -> V2<N> {
        V2 {
            x: m.select(a.x, b.x),
            y: m.select(a.y, b.y),
        }
    }

    /// `self + k d`, as glam's `a + k * d`.
    #[inline(always)]
    pub fn axpy(self, k: f64, d: V2<N>) -> V2<N> {
        V2 {
            x: self.x + k * d.x,
            y: self.y + k * d.y,
        }
    }
}

/// `f64 * DVec2`.
impl<const N: usize> Mul<V2<N>> for L<N> {
    type Output = V2<N>;
    #[inline(always)]
    fn mul(self, v: V2<N>) -> V2<N> {
        V2 {
            x: self * v.x,
            y: self * v.y,
        }
    }
}

/// `f64 * DVec2` with one scalar for every lane.
impl<const N: usize> Mul<V2<N>> for f64 {
    type Output = V2<N>;
    #[inline(always)]
    fn mul(self, v: V2<N>) -> V2<N> {
        V2 {
            x: self * v.x,
            y: self * v.y,
        }
    }
}

impl<const N: usize> Q<N> {
    /// Lane `j` of each component from `f(j)`.
    #[inline(always)]
    pub fn gather(f: impl Fn(usize) -> DQuat) -> Q<N> {
        let q: [DQuat; N] = std::array::from_fn(f);
        Q {
            x: L(std::array::from_fn(|j| q[j].x)),
            y: L(std::array::from_fn(|j| q[j].y)),
            z: L(std::array::from_fn(|j| q[j].z)),
            w: L(std::array::from_fn(|j| q[j].w)),
        }
    }

    /// Lane `j`.
    #[inline(always)]
    pub fn lane(&self, j: usize) -> DQuat {
        DQuat::from_xyzw(self.x.0[j], self.y.0[j], self.z.0[j], self.w.0[j])
    }

    /// `DQuat::mul_vec3` (`DQuat * DVec3`): `v` rotated by the quaternion.
    #[inline(always)]
    pub fn mul_vec3(self, v: V3<N>) -> V3<N> {
        let w = self.w;
        let b = V3::new(self.x, self.y, self.z);
        let b2 = b.dot(b);
        v * (w * w - b2) + b * (v.dot(b) * 2.0) + b.cross(v) * (w * 2.0)
    }

    /// `DQuat::mul_quat`.
    #[inline(always)]
    pub fn mul_quat(self, r: Q<N>) -> Q<N> {
        let (x0, y0, z0, w0) = (self.x, self.y, self.z, self.w);
        let (x1, y1, z1, w1) = (r.x, r.y, r.z, r.w);
        Q {
            x: w0 * x1 + x0 * w1 + y0 * z1 - z0 * y1,
            y: w0 * y1 - x0 * z1 + y0 * w1 + z0 * x1,
            z: w0 * z1 + x0 * y1 - y0 * x1 + z0 * w1,
            w: w0 * w1 - x0 * x1 - y0 * y1 - z0 * z1,
        }
    }

    /// `DQuat * f64`.
    #[inline(always)]
    pub fn scale(self, k: f64) -> Q<N> {
        Q {
            x: self.x * k,
            y: self.y * k,
            z: self.z * k,
            w: self.w * k,
        }
    }

    /// `DQuat * f64` with a scalar per lane.
    #[inline(always)]
    pub fn scale_l(self, k: L<N>) -> Q<N> {
        Q {
            x: self.x * k,
            y: self.y * k,
            z: self.z * k,
            w: self.w * k,
        }
    }

    /// `DQuat + DQuat`.
    #[inline(always)]
    pub fn plus(self, o: Q<N>) -> Q<N> {
        Q {
            x: self.x + o.x,
            y: self.y + o.y,
            z: self.z + o.z,
            w: self.w + o.w,
        }
    }

    /// `DQuat::normalize`: the components times `1 / sqrt(x^2 + y^2 + z^2 + w^2)`.
    #[inline(always)]
    pub fn normalize(self) -> Q<N> {
        let len =
            ((self.x * self.x) + (self.y * self.y) + (self.z * self.z) + (self.w * self.w)).sqrt();
        self.scale_l(1.0 / len)
    }
}

impl<const N: usize> M3<N> {
    /// `DMat3::from_quat`.
    #[inline(always)]
    pub fn from_quat(r: Q<N>) -> M3<N> {
        let x2 = r.x + r.x;
        let y2 = r.y + r.y;
        let z2 = r.z + r.z;
        let xx = r.x * x2;
        let xy = r.x * y2;
        let xz = r.x * z2;
        let yy = r.y * y2;
        let yz = r.y * z2;
        let zz = r.z * z2;
        let wx = r.w * x2;
        let wy = r.w * y2;
        let wz = r.w * z2;
        M3 {
            x_axis: V3::new(1.0 - (yy + zz), xy + wz, xz - wy),
            y_axis: V3::new(xy - wz, 1.0 - (xx + zz), yz + wx),
            z_axis: V3::new(xz + wy, yz - wx, 1.0 - (xx + yy)),
        }
    }

    /// Lane `j` of each element from `f(j)`.
    #[inline(always)]
    pub fn gather(f: impl Fn(usize) -> DMat3) -> M3<N> {
        let m: [DMat3; N] = std::array::from_fn(f);
        M3 {
            x_axis: V3::gather(|j| m[j].x_axis),
            y_axis: V3::gather(|j| m[j].y_axis),
            z_axis: V3::gather(|j| m[j].z_axis),
        }
    }

    /// `DMat3::transpose`.
    #[inline(always)]
    pub fn transpose(&self) -> M3<N> {
        M3 {
            x_axis: V3::new(self.x_axis.x, self.y_axis.x, self.z_axis.x),
            y_axis: V3::new(self.x_axis.y, self.y_axis.y, self.z_axis.y),
            z_axis: V3::new(self.x_axis.z, self.y_axis.z, self.z_axis.z),
        }
    }

    /// `DMat3::row(1)`.
    #[inline(always)]
    pub fn row1(&self) -> V3<N> {
        V3::new(self.x_axis.y, self.y_axis.y, self.z_axis.y)
    }

    /// `DMat3::row(2)`.
    #[inline(always)]
    pub fn row2(&self) -> V3<N> {
        V3::new(self.x_axis.z, self.y_axis.z, self.z_axis.z)
    }

    /// `DMat3::mul_vec3`: `x_axis v.x + y_axis v.y + z_axis v.z`.
    #[inline(always)]
    pub fn mul_vec3(&self, v: V3<N>) -> V3<N> {
        let mut res = self.x_axis * v.x;
        res += self.y_axis * v.y;
        res + self.z_axis * v.z
    }
}
