//! The raw pointers of the ABI, checked once: NULL and alignment refused
//! with [`Failure::Null`] / [`Failure::Misaligned`], then a reference or a
//! slice of the stated length. Every `unsafe` of the crate that reads or
//! writes caller memory goes through these functions.

use std::ffi::{c_char, CStr};

use gic::nalgebra::SVector;

use crate::status::Failure;

/// `n` values at `p`, as a slice.
///
/// # Safety
/// `p` is NULL or valid for reads of `n` `f64` for the lifetime `'a`.
pub(crate) unsafe fn input<'a>(
    p: *const f64,
    n: usize,
    name: &'static str,
) -> Result<&'a [f64], Failure> {
    if p.is_null() {
        return Err(Failure::Null(name));
    }
    if !p.is_aligned() {
        return Err(Failure::Misaligned(name));
    }
    // SAFETY: non-NULL and aligned (checked), valid for `n` reads (the caller's contract).
    Ok(unsafe { core::slice::from_raw_parts(p, n) })
}

/// `n` writable values at `p`.
///
/// # Safety
/// `p` is NULL or valid for writes of `n` `f64` for `'a`, and nothing else
/// reads or writes them meanwhile.
pub(crate) unsafe fn output<'a>(
    p: *mut f64,
    n: usize,
    name: &'static str,
) -> Result<&'a mut [f64], Failure> {
    if p.is_null() {
        return Err(Failure::Null(name));
    }
    if !p.is_aligned() {
        return Err(Failure::Misaligned(name));
    }
    // SAFETY: non-NULL and aligned (checked), valid for `n` writes and not
    // aliased (the caller's contract). f64 has no invalid bit patterns, so
    // uninitialised caller memory is fine to overwrite through the slice.
    Ok(unsafe { core::slice::from_raw_parts_mut(p, n) })
}

/// An output buffer of stated length `len` that must hold `needed` values.
///
/// # Safety
/// As [`output`] with `len`.
pub(crate) unsafe fn output_sized<'a>(
    p: *mut f64,
    len: usize,
    needed: usize,
    name: &'static str,
) -> Result<&'a mut [f64], Failure> {
    if len < needed {
        return Err(Failure::Buffer {
            name,
            got: len,
            needed,
        });
    }
    // SAFETY: the caller's contract for `len` values covers the first `needed`.
    unsafe { output(p, needed, name) }
}

/// The object behind a handle.
///
/// # Safety
/// `p` is NULL or a live handle of type `T` from this library, not freed,
/// and not written by another thread meanwhile.
pub(crate) unsafe fn handle<'a, T>(p: *const T, name: &'static str) -> Result<&'a T, Failure> {
    if p.is_null() {
        return Err(Failure::Null(name));
    }
    if !p.is_aligned() {
        return Err(Failure::Misaligned(name));
    }
    // SAFETY: non-NULL, aligned, a live `Box<T>` of ours (the caller's contract).
    Ok(unsafe { &*p })
}

/// The object behind a handle, mutably.
///
/// # Safety
/// As [`handle`], and no other reference to it exists meanwhile (one thread
/// at a time, and not passed twice to the same call).
pub(crate) unsafe fn handle_mut<'a, T>(
    p: *mut T,
    name: &'static str,
) -> Result<&'a mut T, Failure> {
    if p.is_null() {
        return Err(Failure::Null(name));
    }
    if !p.is_aligned() {
        return Err(Failure::Misaligned(name));
    }
    // SAFETY: non-NULL, aligned, a live `Box<T>` of ours, unaliased (the caller's contract).
    Ok(unsafe { &mut *p })
}

/// Stores a new handle into `*out`. `out` was checked by [`out_ptr`].
pub(crate) fn give<T>(out: &mut *mut T, value: T) {
    *out = Box::into_raw(Box::new(value));
}

/// The out-pointer of a constructor, checked (NULL refused) and set to NULL
/// until the constructor succeeds.
///
/// # Safety
/// `out` is NULL or valid for writing one pointer.
pub(crate) unsafe fn out_ptr<'a, T>(
    out: *mut *mut T,
    name: &'static str,
) -> Result<&'a mut *mut T, Failure> {
    if out.is_null() {
        return Err(Failure::Null(name));
    }
    if !out.is_aligned() {
        return Err(Failure::Misaligned(name));
    }
    // SAFETY: non-NULL, aligned, writable (the caller's contract); a raw
    // write first, so an uninitialised `*out` is never read.
    unsafe {
        out.write(core::ptr::null_mut());
        Ok(&mut *out)
    }
}

/// Frees a handle made by [`give`]; NULL is a no-op.
///
/// # Safety
/// `p` is NULL or a live handle of type `T`, not used afterwards.
pub(crate) unsafe fn free<T>(p: *mut T) {
    if !p.is_null() {
        // SAFETY: made by `Box::into_raw` in `give` (the caller's contract), freed once.
        drop(unsafe { Box::from_raw(p) });
    }
}

/// A NUL-terminated UTF-8 string argument.
///
/// # Safety
/// `p` is NULL or points to a NUL-terminated string valid for `'a`.
pub(crate) unsafe fn string<'a>(p: *const c_char, name: &'static str) -> Result<&'a str, Failure> {
    if p.is_null() {
        return Err(Failure::Null(name));
    }
    // SAFETY: non-NULL and NUL-terminated (the caller's contract).
    let c = unsafe { CStr::from_ptr(p) };
    c.to_str()
        .map_err(|_| Failure::Argument("a string argument is not valid UTF-8"))
}

/// `s` as an `N`-vector, every entry finite (else [`Failure::NonFiniteArg`]).
pub(crate) fn finite_vector<const N: usize>(
    s: &[f64],
    name: &'static str,
) -> Result<SVector<f64, N>, Failure> {
    if let Some(index) = s.iter().position(|x| !x.is_finite()) {
        return Err(Failure::NonFiniteArg {
            name,
            index,
            value: s[index],
        });
    }
    Ok(SVector::<f64, N>::from_column_slice(&s[..N]))
}

/// `s` (length `N`) as an `N`-vector, values not inspected.
pub(crate) fn vector<const N: usize>(s: &[f64]) -> SVector<f64, N> {
    SVector::<f64, N>::from_column_slice(&s[..N])
}

/// `n` must equal the handle's joint count `dof`.
pub(crate) fn same_dof(name: &'static str, n: usize, dof: usize) -> Result<(), Failure> {
    if n == dof {
        Ok(())
    } else {
        Err(Failure::Dof {
            name,
            got: n,
            expected: dof,
        })
    }
}
