//! A scalar that counts its own arithmetic: an f64 whose every operation
//! adds one to a thread-local counter of its kind. `Model<Counted>` runs the
//! same generic code as `Model<f64>` on the same values (each operation is
//! the f64 operation), so a step taken in it is a real step and its counts
//! are the work of that step, branches included.
//!
//! Negation, `conjugate`, constants and conversions are not counted (a sign
//! flip is an operand modifier on GPUs; the rest is no arithmetic).

use std::cell::Cell;
use std::fmt;
use std::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Rem, RemAssign, Sub, SubAssign};

use approx::{AbsDiffEq, RelativeEq, UlpsEq};
use nalgebra::{ComplexField, Field, RealField, SimdValue};
use num_traits::{FromPrimitive, Num, One, Signed, Zero};
use simba::scalar::SubsetOf;

use super::real::Real;

/// What an operation is counted as.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(usize)]
pub enum Op {
    /// + and − (and each half of a `mul_add`).
    Add,
    Mul,
    /// ÷, reciprocals and remainders.
    Div,
    /// Comparisons, min, max, abs, clamp, sign tests.
    Cmp,
    /// floor, ceil, round, trunc, fract.
    Round,
    Sqrt,
    Sin,
    Cos,
    /// One call giving both.
    SinCos,
    Tan,
    Asin,
    Acos,
    Atan,
    Atan2,
    /// sinh, cosh, tanh and their inverses.
    Hyperbolic,
    /// exp, exp2, exp_m1.
    Exp,
    /// ln, ln_1p, log, log2, log10.
    Ln,
    /// powf, powi, powc.
    Pow,
    Cbrt,
    Hypot,
}

pub const OPS: usize = 20;

impl Op {
    pub const ALL: [Op; OPS] = [
        Op::Add, Op::Mul, Op::Div, Op::Cmp, Op::Round, Op::Sqrt, Op::Sin, Op::Cos, Op::SinCos, Op::Tan,
        Op::Asin, Op::Acos, Op::Atan, Op::Atan2, Op::Hyperbolic, Op::Exp, Op::Ln, Op::Pow, Op::Cbrt, Op::Hypot,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Op::Add => "add",
            Op::Mul => "mul",
            Op::Div => "div",
            Op::Cmp => "cmp",
            Op::Round => "round",
            Op::Sqrt => "sqrt",
            Op::Sin => "sin",
            Op::Cos => "cos",
            Op::SinCos => "sin_cos",
            Op::Tan => "tan",
            Op::Asin => "asin",
            Op::Acos => "acos",
            Op::Atan => "atan",
            Op::Atan2 => "atan2",
            Op::Hyperbolic => "hyperbolic",
            Op::Exp => "exp",
            Op::Ln => "ln",
            Op::Pow => "pow",
            Op::Cbrt => "cbrt",
            Op::Hypot => "hypot",
        }
    }

    /// One flop each: the four operations, comparisons and rounding.
    pub fn is_flop(self) -> bool {
        matches!(self, Op::Add | Op::Mul | Op::Div | Op::Cmp | Op::Round)
    }

    /// Functions a GPU evaluates by a polynomial or a special unit.
    pub fn is_transcendental(self) -> bool {
        !self.is_flop() && self != Op::Sqrt
    }
}

thread_local! {
    static COUNTS: [Cell<u64>; OPS] = const { [const { Cell::new(0) }; OPS] };
}

#[inline(always)]
fn tick(op: Op) {
    COUNTS.with(|c| c[op as usize].set(c[op as usize].get() + 1));
}

/// Operations counted on this thread, by kind.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Counts(pub [u64; OPS]);

impl Counts {
    /// Everything counted on this thread so far.
    pub fn now() -> Self {
        Counts(COUNTS.with(|c| std::array::from_fn(|k| c[k].get())))
    }

    pub fn get(&self, op: Op) -> u64 {
        self.0[op as usize]
    }

    pub fn flops(&self) -> u64 {
        Op::ALL.iter().filter(|o| o.is_flop()).map(|&o| self.get(o)).sum()
    }

    pub fn sqrts(&self) -> u64 {
        self.get(Op::Sqrt)
    }

    pub fn transcendentals(&self) -> u64 {
        Op::ALL.iter().filter(|o| o.is_transcendental()).map(|&o| self.get(o)).sum()
    }

    fn since(&self, before: &Counts) -> Counts {
        Counts(std::array::from_fn(|k| self.0[k] - before.0[k]))
    }
}

impl Add for Counts {
    type Output = Counts;
    fn add(self, o: Counts) -> Counts {
        Counts(std::array::from_fn(|k| self.0[k] + o.0[k]))
    }
}

/// Runs `f` and returns what it counted on this thread (nests: the counts
/// of an enclosing measurement include these).
pub fn counting<R>(f: impl FnOnce() -> R) -> (R, Counts) {
    let before = Counts::now();
    let r = f();
    (r, Counts::now().since(&before))
}

/// An f64 that counts its operations.
#[derive(Clone, Copy, Default, PartialEq)]
#[repr(transparent)]
pub struct Counted(pub f64);

impl fmt::Debug for Counted {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Debug::fmt(&self.0, f)
    }
}

impl fmt::Display for Counted {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Display::fmt(&self.0, f)
    }
}

impl PartialOrd for Counted {
    #[inline(always)]
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        tick(Op::Cmp);
        self.0.partial_cmp(&o.0)
    }
}

macro_rules! binary {
    ($($Trait:ident $method:ident $Assign:ident $assign:ident $op:expr, $sym:tt;)*) => {$(
        impl $Trait for Counted {
            type Output = Counted;
            #[inline(always)]
            fn $method(self, o: Counted) -> Counted {
                tick($op);
                Counted(self.0 $sym o.0)
            }
        }
        impl $Assign for Counted {
            #[inline(always)]
            fn $assign(&mut self, o: Counted) {
                *self = $Trait::$method(*self, o);
            }
        }
    )*};
}

binary! {
    Add add AddAssign add_assign Op::Add, +;
    Sub sub SubAssign sub_assign Op::Add, -;
    Mul mul MulAssign mul_assign Op::Mul, *;
    Div div DivAssign div_assign Op::Div, /;
    Rem rem RemAssign rem_assign Op::Div, %;
}

impl Neg for Counted {
    type Output = Counted;
    #[inline(always)]
    fn neg(self) -> Counted {
        Counted(-self.0)
    }
}

impl Zero for Counted {
    fn zero() -> Self {
        Counted(0.0)
    }
    fn is_zero(&self) -> bool {
        tick(Op::Cmp);
        self.0 == 0.0
    }
}

impl One for Counted {
    fn one() -> Self {
        Counted(1.0)
    }
}

impl Num for Counted {
    type FromStrRadixErr = <f64 as Num>::FromStrRadixErr;
    fn from_str_radix(s: &str, radix: u32) -> Result<Self, Self::FromStrRadixErr> {
        f64::from_str_radix(s, radix).map(Counted)
    }
}

impl FromPrimitive for Counted {
    fn from_i64(n: i64) -> Option<Self> {
        f64::from_i64(n).map(Counted)
    }
    fn from_u64(n: u64) -> Option<Self> {
        f64::from_u64(n).map(Counted)
    }
    fn from_f64(n: f64) -> Option<Self> {
        Some(Counted(n))
    }
    fn from_f32(n: f32) -> Option<Self> {
        Some(Counted(n as f64))
    }
}

impl Signed for Counted {
    fn abs(&self) -> Self {
        tick(Op::Cmp);
        Counted(self.0.abs())
    }
    fn abs_sub(&self, o: &Self) -> Self {
        tick(Op::Add);
        tick(Op::Cmp);
        Counted(if self.0 <= o.0 { 0.0 } else { self.0 - o.0 })
    }
    fn signum(&self) -> Self {
        tick(Op::Cmp);
        Counted(Signed::signum(&self.0))
    }
    fn is_positive(&self) -> bool {
        tick(Op::Cmp);
        self.0 > 0.0
    }
    fn is_negative(&self) -> bool {
        tick(Op::Cmp);
        self.0 < 0.0
    }
}

impl SimdValue for Counted {
    const LANES: usize = 1;
    type Element = Counted;
    type SimdBool = bool;
    fn splat(v: Counted) -> Self {
        v
    }
    fn extract(&self, _: usize) -> Counted {
        *self
    }
    unsafe fn extract_unchecked(&self, _: usize) -> Counted {
        *self
    }
    fn replace(&mut self, _: usize, v: Counted) {
        *self = v
    }
    unsafe fn replace_unchecked(&mut self, _: usize, v: Counted) {
        *self = v
    }
    fn select(self, cond: bool, other: Self) -> Self {
        if cond {
            self
        } else {
            other
        }
    }
}

impl Field for Counted {}

impl SubsetOf<Counted> for Counted {
    fn to_superset(&self) -> Counted {
        *self
    }
    fn from_superset_unchecked(e: &Counted) -> Self {
        *e
    }
    fn is_in_subset(_: &Counted) -> bool {
        true
    }
}

macro_rules! float_subset {
    ($($t:ty),*) => {$(
        impl SubsetOf<Counted> for $t {
            fn to_superset(&self) -> Counted {
                Counted(*self as f64)
            }
            fn from_superset_unchecked(e: &Counted) -> Self {
                e.0 as $t
            }
            fn is_in_subset(_: &Counted) -> bool {
                true
            }
        }
    )*};
}

float_subset!(f32, f64);

impl AbsDiffEq for Counted {
    type Epsilon = Counted;
    fn default_epsilon() -> Counted {
        Counted(f64::default_epsilon())
    }
    fn abs_diff_eq(&self, o: &Self, eps: Counted) -> bool {
        self.0.abs_diff_eq(&o.0, eps.0)
    }
}

impl RelativeEq for Counted {
    fn default_max_relative() -> Counted {
        Counted(f64::default_max_relative())
    }
    fn relative_eq(&self, o: &Self, eps: Counted, rel: Counted) -> bool {
        self.0.relative_eq(&o.0, eps.0, rel.0)
    }
}

impl UlpsEq for Counted {
    fn default_max_ulps() -> u32 {
        f64::default_max_ulps()
    }
    fn ulps_eq(&self, o: &Self, eps: Counted, ulps: u32) -> bool {
        self.0.ulps_eq(&o.0, eps.0, ulps)
    }
}

/// Unary functions delegated to f64's, one count of `$op` each.
macro_rules! unary {
    ($($name:ident $op:expr;)*) => {$(
        #[inline(always)]
        fn $name(self) -> Self {
            tick($op);
            Counted(<f64 as ComplexField>::$name(self.0))
        }
    )*};
}

impl ComplexField for Counted {
    type RealField = Counted;

    fn from_real(re: Self) -> Self {
        re
    }
    fn real(self) -> Self {
        self
    }
    fn imaginary(self) -> Self {
        Counted(0.0)
    }
    fn modulus(self) -> Self {
        ComplexField::abs(self)
    }
    fn modulus_squared(self) -> Self {
        self * self
    }
    fn argument(self) -> Self {
        tick(Op::Cmp);
        Counted(<f64 as ComplexField>::argument(self.0))
    }
    fn norm1(self) -> Self {
        ComplexField::abs(self)
    }
    fn scale(self, factor: Self) -> Self {
        self * factor
    }
    fn unscale(self, factor: Self) -> Self {
        self / factor
    }
    fn recip(self) -> Self {
        tick(Op::Div);
        Counted(1.0 / self.0)
    }
    fn conjugate(self) -> Self {
        self
    }
    fn mul_add(self, a: Self, b: Self) -> Self {
        tick(Op::Mul);
        tick(Op::Add);
        Counted(self.0.mul_add(a.0, b.0))
    }
    fn abs(self) -> Self {
        tick(Op::Cmp);
        Counted(self.0.abs())
    }
    fn hypot(self, o: Self) -> Self {
        tick(Op::Hypot);
        Counted(self.0.hypot(o.0))
    }
    fn sin_cos(self) -> (Self, Self) {
        tick(Op::SinCos);
        let (s, c) = self.0.sin_cos();
        (Counted(s), Counted(c))
    }
    fn sinh_cosh(self) -> (Self, Self) {
        tick(Op::Hyperbolic);
        let (s, c) = <f64 as ComplexField>::sinh_cosh(self.0);
        (Counted(s), Counted(c))
    }
    fn log(self, base: Self) -> Self {
        tick(Op::Ln);
        Counted(self.0.log(base.0))
    }
    fn powi(self, n: i32) -> Self {
        tick(Op::Pow);
        Counted(self.0.powi(n))
    }
    fn powf(self, n: Self) -> Self {
        tick(Op::Pow);
        Counted(self.0.powf(n.0))
    }
    fn powc(self, n: Self) -> Self {
        tick(Op::Pow);
        Counted(self.0.powf(n.0))
    }
    fn is_finite(&self) -> bool {
        self.0.is_finite()
    }
    fn try_sqrt(self) -> Option<Self> {
        tick(Op::Sqrt);
        <f64 as ComplexField>::try_sqrt(self.0).map(Counted)
    }

    unary! {
        floor Op::Round; ceil Op::Round; round Op::Round; trunc Op::Round; fract Op::Round;
        signum Op::Cmp;
        sqrt Op::Sqrt; cbrt Op::Cbrt;
        sin Op::Sin; cos Op::Cos; tan Op::Tan; asin Op::Asin; acos Op::Acos; atan Op::Atan;
        sinh Op::Hyperbolic; cosh Op::Hyperbolic; tanh Op::Hyperbolic;
        asinh Op::Hyperbolic; acosh Op::Hyperbolic; atanh Op::Hyperbolic;
        exp Op::Exp; exp2 Op::Exp; exp_m1 Op::Exp;
        ln Op::Ln; ln_1p Op::Ln; log2 Op::Ln; log10 Op::Ln;
    }
}

/// Constants, uncounted.
macro_rules! constants {
    ($($name:ident)*) => {$(
        fn $name() -> Self {
            Counted(<f64 as RealField>::$name())
        }
    )*};
}

impl RealField for Counted {
    fn is_sign_positive(&self) -> bool {
        tick(Op::Cmp);
        self.0.is_sign_positive()
    }
    fn is_sign_negative(&self) -> bool {
        tick(Op::Cmp);
        self.0.is_sign_negative()
    }
    fn copysign(self, sign: Self) -> Self {
        tick(Op::Cmp);
        Counted(self.0.copysign(sign.0))
    }
    fn max(self, o: Self) -> Self {
        tick(Op::Cmp);
        Counted(RealField::max(self.0, o.0))
    }
    fn min(self, o: Self) -> Self {
        tick(Op::Cmp);
        Counted(RealField::min(self.0, o.0))
    }
    fn clamp(self, lo: Self, hi: Self) -> Self {
        tick(Op::Cmp);
        tick(Op::Cmp);
        Counted(RealField::clamp(self.0, lo.0, hi.0))
    }
    fn atan2(self, o: Self) -> Self {
        tick(Op::Atan2);
        Counted(self.0.atan2(o.0))
    }
    fn min_value() -> Option<Self> {
        Some(Counted(f64::MIN))
    }
    fn max_value() -> Option<Self> {
        Some(Counted(f64::MAX))
    }
    constants!(pi two_pi frac_pi_2 frac_pi_3 frac_pi_4 frac_pi_6 frac_pi_8 frac_1_pi frac_2_pi frac_2_sqrt_pi e log2_e log10_e ln_2 ln_10);
}

impl Real for Counted {
    fn c(x: f64) -> Self {
        Counted(x)
    }
    fn to_f64(self) -> f64 {
        self.0
    }
}
