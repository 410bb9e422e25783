//! The joint counts this binding supports at run time. The library is
//! generic over the const `N`; Python learns `N` from a URDF file or an
//! array's length, so each supported count is one enum variant, and
//! [`dispatch!`] runs the same code for whichever it holds. Supporting
//! another count is one more variant in [`by_dof!`]'s list (and in
//! [`SUPPORTED`]).

/// The supported joint counts, as the error message names them.
pub const SUPPORTED: &str = "6 and 7 joints";

/// Defines `enum $name { J6($ty<6>), J7($ty<7>) }` with `dof()` and `From`.
macro_rules! by_dof {
    ($(#[$m:meta])* $name:ident, $ty:ident) => {
        $(#[$m])*
        #[derive(Clone)]
        // The variants differ by one joint's worth of fixed-size data.
        #[allow(clippy::large_enum_variant)]
        pub enum $name {
            /// 6 joints.
            J6($ty<6>),
            /// 7 joints.
            J7($ty<7>),
        }

        impl $name {
            /// The joint count `N`.
            #[allow(dead_code)]
            pub fn dof(&self) -> usize {
                match self {
                    $name::J6(_) => 6,
                    $name::J7(_) => 7,
                }
            }
        }

        impl From<$ty<6>> for $name {
            fn from(x: $ty<6>) -> Self {
                $name::J6(x)
            }
        }

        impl From<$ty<7>> for $name {
            fn from(x: $ty<7>) -> Self {
                $name::J7(x)
            }
        }
    };
}
pub(crate) use by_dof;

/// `dispatch!(value, x, N => expr)`: `expr` with `x` bound to the variant's
/// content and the const `N` its joint count.
macro_rules! dispatch {
    ($e:expr, $enum:ident, $x:ident, $n:ident => $body:expr) => {
        match $e {
            $enum::J6($x) => {
                #[allow(dead_code)]
                const $n: usize = 6;
                $body
            }
            $enum::J7($x) => {
                #[allow(dead_code)]
                const $n: usize = 7;
                $body
            }
        }
    };
}
pub(crate) use dispatch;

/// `pair!(a, b, x, y, N => expr, mismatch)`: `expr` when two values hold the
/// same joint count, else `mismatch` (`(n_a, n_b)` bound to `$na`, `$nb`).
macro_rules! pair {
    ($a:expr, $ea:ident, $b:expr, $eb:ident, $x:ident, $y:ident, $n:ident => $body:expr, else $na:ident, $nb:ident => $mismatch:expr) => {
        match ($a, $b) {
            ($ea::J6($x), $eb::J6($y)) => {
                #[allow(dead_code)]
                const $n: usize = 6;
                $body
            }
            ($ea::J7($x), $eb::J7($y)) => {
                #[allow(dead_code)]
                const $n: usize = 7;
                $body
            }
            (a, b) => {
                let $na = a.dof();
                let $nb = b.dof();
                $mismatch
            }
        }
    };
}
pub(crate) use pair;
