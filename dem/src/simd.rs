//! Data movement of the pair loop in packed SIMD: 4 x 4 transposes between
//! per-particle rows ([`crate::state::Rows`]) and per-contact lanes, the
//! scatter of four contacts' forces to their particles, and the left-packing
//! of the touching pairs.
//!
//! Only data moves here (no arithmetic), so the AVX paths, used where the
//! build targets AVX (`.cargo/config.toml`: the processor it runs on), and
//! the portable ones give the same bits.

use wide::f64x4 as V;

#[cfg(all(target_arch = "x86_64", target_feature = "avx"))]
use std::arch::x86_64::*;

/// Two f64 of one row (an SSE register where the build has AVX).
#[cfg(all(target_arch = "x86_64", target_feature = "avx"))]
pub(crate) type Half = __m128d;
/// Two f64 of one row (an SSE register where the build has AVX).
#[cfg(not(all(target_arch = "x86_64", target_feature = "avx")))]
pub(crate) type Half = [f64; 2];

#[cfg(all(target_arch = "x86_64", target_feature = "avx"))]
#[inline(always)]
fn v(x: __m256d) -> V {
    // SAFETY: f64x4 is four f64 in lane order (repr(C), 32 bytes), as is
    // __m256d.
    unsafe { std::mem::transmute::<__m256d, V>(x) }
}

#[cfg(all(target_arch = "x86_64", target_feature = "avx"))]
#[inline(always)]
fn m(x: V) -> __m256d {
    // SAFETY: as in `v`.
    unsafe { std::mem::transmute::<V, __m256d>(x) }
}

/// The columns of four rows: `out[c]` = (r0[c], r1[c], r2[c], r3[c]).
#[inline(always)]
pub(crate) fn columns(r: [&[f64; 4]; 4]) -> [V; 4] {
    #[cfg(all(target_arch = "x86_64", target_feature = "avx"))]
    {
        // SAFETY: AVX is enabled at compile time, and each load reads two
        // f64 inside one row.
        unsafe {
            #[inline(always)]
            unsafe fn pair(a: &[f64; 4], b: &[f64; 4], o: usize) -> __m256d {
                // (a[o], a[o + 1], b[o], b[o + 1])
                unsafe {
                    _mm256_insertf128_pd::<1>(
                        _mm256_castpd128_pd256(_mm_loadu_pd(a.as_ptr().add(o))),
                        _mm_loadu_pd(b.as_ptr().add(o)),
                    )
                }
            }
            let a02 = pair(r[0], r[2], 0);
            let a13 = pair(r[1], r[3], 0);
            let b02 = pair(r[0], r[2], 2);
            let b13 = pair(r[1], r[3], 2);
            [
                v(_mm256_unpacklo_pd(a02, a13)),
                v(_mm256_unpackhi_pd(a02, a13)),
                v(_mm256_unpacklo_pd(b02, b13)),
                v(_mm256_unpackhi_pd(b02, b13)),
            ]
        }
    }
    #[cfg(not(all(target_arch = "x86_64", target_feature = "avx")))]
    {
        std::array::from_fn(|c| V::new([r[0][c], r[1][c], r[2][c], r[3][c]]))
    }
}

/// The rows of six columns, as halves: `out[l][h]` = (c[2h][l], c[2h + 1][l]),
/// so that `out[l]` is lane l's six values in column order.
#[inline(always)]
pub(crate) fn halves(c: [V; 6]) -> [[Half; 3]; 4] {
    #[cfg(all(target_arch = "x86_64", target_feature = "avx"))]
    {
        // SAFETY: AVX is enabled at compile time (register operations only).
        unsafe {
            let lo = [0, 1, 2].map(|h| _mm256_unpacklo_pd(m(c[2 * h]), m(c[2 * h + 1])));
            let hi = [0, 1, 2].map(|h| _mm256_unpackhi_pd(m(c[2 * h]), m(c[2 * h + 1])));
            [
                lo.map(|x| _mm256_castpd256_pd128(x)),
                hi.map(|x| _mm256_castpd256_pd128(x)),
                lo.map(|x| _mm256_extractf128_pd::<1>(x)),
                hi.map(|x| _mm256_extractf128_pd::<1>(x)),
            ]
        }
    }
    #[cfg(not(all(target_arch = "x86_64", target_feature = "avx")))]
    {
        let a = c.map(|x| x.to_array());
        std::array::from_fn(|l| std::array::from_fn(|h| [a[2 * h][l], a[2 * h + 1][l]]))
    }
}

/// `dst[k] += row[k]` for the six values of a row of [`halves`].
#[inline(always)]
pub(crate) fn add_row(dst: &mut [f64; 6], row: [Half; 3]) {
    #[cfg(all(target_arch = "x86_64", target_feature = "avx"))]
    {
        // SAFETY: AVX is enabled; each access is two f64 inside `dst`.
        unsafe {
            let p = dst.as_mut_ptr();
            for (h, r) in row.into_iter().enumerate() {
                let q = p.add(2 * h);
                _mm_storeu_pd(q, _mm_add_pd(_mm_loadu_pd(q), r));
            }
        }
    }
    #[cfg(not(all(target_arch = "x86_64", target_feature = "avx")))]
    {
        for h in 0..3 {
            dst[2 * h] += row[h][0];
            dst[2 * h + 1] += row[h][1];
        }
    }
}

/// `dst = row` for the six values of a row of [`halves`].
#[inline(always)]
pub(crate) fn store_row(dst: &mut [f64; 6], row: [Half; 3]) {
    #[cfg(all(target_arch = "x86_64", target_feature = "avx"))]
    {
        // SAFETY: AVX is enabled; each store is two f64 inside `dst`.
        unsafe {
            let p = dst.as_mut_ptr();
            for (h, r) in row.into_iter().enumerate() {
                _mm_storeu_pd(p.add(2 * h), r);
            }
        }
    }
    #[cfg(not(all(target_arch = "x86_64", target_feature = "avx")))]
    {
        for h in 0..3 {
            dst[2 * h] = row[h][0];
            dst[2 * h + 1] = row[h][1];
        }
    }
}

/// (a[o], a[o + 1], a[o + 2], a[o + 3]).
#[inline(always)]
pub(crate) fn load4(a: &[f64; 6], o: usize) -> V {
    assert!(o + 4 <= 6);
    #[cfg(all(target_arch = "x86_64", target_feature = "avx"))]
    {
        // SAFETY: AVX is enabled; o + 4 <= 6 (asserted).
        unsafe { v(_mm256_loadu_pd(a.as_ptr().add(o))) }
    }
    #[cfg(not(all(target_arch = "x86_64", target_feature = "avx")))]
    {
        V::new([a[o], a[o + 1], a[o + 2], a[o + 3]])
    }
}

/// (x[1], x[2], x[3], x[3]): the lanes moved down by one.
#[inline(always)]
pub(crate) fn down1(x: V) -> V {
    #[cfg(all(target_arch = "x86_64", target_feature = "avx2"))]
    {
        // SAFETY: AVX2 is enabled (a register operation).
        unsafe { v(_mm256_permute4x64_pd::<0b11_11_10_01>(m(x))) }
    }
    #[cfg(not(all(target_arch = "x86_64", target_feature = "avx2")))]
    {
        let a = x.to_array();
        V::new([a[1], a[2], a[3], a[3]])
    }
}

/// (new[0], new[1], new[2], old[3]).
#[inline(always)]
pub(crate) fn keep_lane3(new: V, old: V) -> [f64; 4] {
    #[cfg(all(target_arch = "x86_64", target_feature = "avx"))]
    {
        // SAFETY: AVX is enabled (a register operation).
        unsafe { v(_mm256_blend_pd::<0b1000>(m(new), m(old))).to_array() }
    }
    #[cfg(not(all(target_arch = "x86_64", target_feature = "avx")))]
    {
        let (a, b) = (new.to_array(), old.to_array());
        [a[0], a[1], a[2], b[3]]
    }
}

/// -x, exactly (the sign bit flipped, as scalar negation does; `0 - x`
/// would turn -0 into +0).
#[inline(always)]
pub(crate) fn neg(x: V) -> V {
    x ^ V::splat(-0.0)
}

/// For each 4-bit mask, the u32 lanes that move the set u64 lanes of a
/// vector to its front, in order.
#[cfg(all(target_arch = "x86_64", target_feature = "avx2"))]
static PACK: [[u32; 8]; 16] = {
    let mut t = [[0u32; 8]; 16];
    let mut mask = 0;
    while mask < 16 {
        let (mut k, mut l) = (0, 0);
        while l < 4 {
            if mask & (1 << l) != 0 {
                t[mask][2 * k] = 2 * l as u32;
                t[mask][2 * k + 1] = 2 * l as u32 + 1;
                k += 1;
            }
            l += 1;
        }
        mask += 1;
    }
    t
};

/// Appends the keys of the lanes set in `mask` (bits 0..4) to `out` from
/// `*cnt` on, in lane order, and advances `*cnt` by their number. Writes
/// four slots from `*cnt` whatever the mask.
///
/// # Safety
/// `*cnt + 4 <= out.len()`.
#[inline(always)]
pub(crate) unsafe fn left_pack(keys: &[u64; 4], mask: u32, out: &mut [u64], cnt: &mut usize) {
    debug_assert!(*cnt + 4 <= out.len() && mask < 16);
    #[cfg(all(target_arch = "x86_64", target_feature = "avx2"))]
    {
        // SAFETY: AVX2 is enabled; the caller guarantees four slots from
        // *cnt; mask < 16 (four lanes' bits).
        unsafe {
            let k = _mm256_loadu_si256(keys.as_ptr() as *const __m256i);
            let idx =
                _mm256_loadu_si256(PACK.get_unchecked(mask as usize).as_ptr() as *const __m256i);
            _mm256_storeu_si256(
                out.as_mut_ptr().add(*cnt) as *mut __m256i,
                _mm256_permutevar8x32_epi32(k, idx),
            );
        }
        *cnt += mask.count_ones() as usize;
    }
    #[cfg(not(all(target_arch = "x86_64", target_feature = "avx2")))]
    {
        for l in 0..4 {
            // SAFETY: *cnt <= the start + l < out.len() (the caller's).
            unsafe { *out.get_unchecked_mut(*cnt) = keys[l] };
            *cnt += ((mask >> l) & 1) as usize;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_and_halves_move_every_value_to_its_place() {
        let rows: [[f64; 4]; 4] =
            std::array::from_fn(|l| std::array::from_fn(|c| (10 * l + c) as f64));
        let c = columns([&rows[0], &rows[1], &rows[2], &rows[3]]);
        for (k, col) in c.iter().enumerate() {
            assert_eq!(col.to_array(), [0, 1, 2, 3].map(|l| (10 * l + k) as f64));
        }
        let six: [V; 6] =
            std::array::from_fn(|k| V::new([0, 1, 2, 3].map(|l| (10 * l + k) as f64)));
        let h = halves(six);
        for l in 0..4 {
            let mut dst = [0.5; 6];
            add_row(&mut dst, h[l]);
            assert_eq!(dst, std::array::from_fn(|k| (10 * l + k) as f64 + 0.5));
            store_row(&mut dst, h[l]);
            assert_eq!(dst, std::array::from_fn(|k| (10 * l + k) as f64));
        }
        let ft = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0];
        assert_eq!(load4(&ft, 0).to_array(), [1.0, 2.0, 3.0, 4.0]);
        assert_eq!(down1(load4(&ft, 2)).to_array(), [4.0, 5.0, 6.0, 6.0]);
        assert_eq!(
            keep_lane3(V::new([1.0, 2.0, 3.0, 4.0]), V::splat(9.0)),
            [1.0, 2.0, 3.0, 9.0]
        );
        let z = neg(V::new([0.0, -0.0, 1.5, -2.0])).to_array();
        assert_eq!(
            z.map(f64::to_bits),
            [-0.0, 0.0, -1.5, 2.0f64].map(f64::to_bits)
        );
    }

    #[test]
    fn left_pack_keeps_the_set_lanes_in_order() {
        let keys = [11u64 << 32 | 1, 22 << 32 | 2, 33 << 32 | 3, 44 << 32 | 4];
        for mask in 0..16u32 {
            let mut out = [0u64; 9];
            let mut cnt = 1;
            unsafe { left_pack(&keys, mask, &mut out, &mut cnt) };
            let want: Vec<u64> = (0..4)
                .filter(|l| mask & (1 << l) != 0)
                .map(|l| keys[l])
                .collect();
            assert_eq!(cnt, 1 + want.len());
            assert_eq!(&out[1..cnt], &want[..], "mask {mask:04b}");
        }
    }
}
