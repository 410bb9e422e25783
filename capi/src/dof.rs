//! The joint counts the ABI supports at run time (6 and 7). The library is
//! generic over the const `N`; a C caller states `n` at run time, so every
//! handle holds an enum with one variant per supported count and
//! [`dispatch!`] runs the same code for whichever it holds (the pattern of
//! the Python binding, `python/src/dof.rs`).

/// Defines `enum $name { J6($ty<6>), J7($ty<7>) }` with `dof()` and `From`.
macro_rules! by_dof {
    ($(#[$m:meta])* $name:ident, $ty:ident) => {
        $(#[$m])*
        #[derive(Clone)]
        // The variants differ by one joint's worth of fixed-size data.
        #[allow(clippy::large_enum_variant)]
        pub(crate) enum $name {
            J6($ty<6>),
            J7($ty<7>),
        }

        impl $name {
            /// The joint count `N`.
            #[allow(dead_code)]
            pub(crate) fn dof(&self) -> usize {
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

/// `dispatch!(value, Enum, x, N => expr)`: `expr` with `x` bound to the
/// variant's content and the const `N` its joint count.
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

/// `pair!(a, A, b, B, x, y, N => expr)`: `expr` when two values hold the
/// same joint count, else a [`Failure::Dof`](crate::status::Failure) naming
/// `$what`.
macro_rules! pair {
    ($a:expr, $ea:ident, $b:expr, $eb:ident, $x:ident, $y:ident, $n:ident, $what:expr => $body:expr) => {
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
                return Err($crate::status::Failure::Dof {
                    name: $what,
                    got: b.dof(),
                    expected: a.dof(),
                })
            }
        }
    };
}
pub(crate) use pair;
