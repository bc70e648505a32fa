//! The particles as a structure of arrays: one array per quantity, indexed by
//! the particle's current slot. Slots are reordered along a space-filling
//! order at neighbour-list rebuilds ([`Particles::permute`]); `tag` keeps
//! each particle's permanent identity.

/// Per-particle state. Vectors are 3-arrays (x, y, z); `ft` holds the force
/// (0..3) and torque (3..6) accumulated in a step.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Particles {
    /// Positions, m.
    pub pos: Vec<[f64; 3]>,
    /// Velocities, m/s.
    pub vel: Vec<[f64; 3]>,
    /// Angular velocities, rad/s.
    pub omega: Vec<[f64; 3]>,
    /// Force (N) and torque (N m) on each particle.
    pub ft: Vec<[f64; 6]>,
    /// Radii, m.
    pub radius: Vec<f64>,
    /// 1 / mass, 1/kg.
    pub inv_mass: Vec<f64>,
    /// 1 / moment of inertia (2/5 m r^2 for a solid sphere), 1/(kg m^2).
    pub inv_inertia: Vec<f64>,
    /// Species index.
    pub species: Vec<u8>,
    /// Permanent particle id (0-based).
    pub tag: Vec<u32>,
    /// Tangential spring history of Eq. (fric2), m: mantle (0..3), left end
    /// cap (3..6), right end cap (6..9); zero out of contact.
    pub wall_xi: Vec<[f64; 9]>,
    /// Which history slots of `wall_xi` may be non-zero (bits 0, 1, 2): the
    /// force stage reads a particle's history only when it touches a wall
    /// or this is set, so a particle far from the walls costs one byte.
    pub wall_on: Vec<u8>,
}

impl Particles {
    /// Number of particles.
    pub fn len(&self) -> usize {
        self.pos.len()
    }

    /// True when there are none.
    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }

    /// Adds one particle at rest.
    pub fn push(&mut self, pos: [f64; 3], radius: f64, mass: f64, species: u8) {
        let tag = self.pos.len() as u32;
        self.pos.push(pos);
        self.vel.push([0.0; 3]);
        self.omega.push([0.0; 3]);
        self.ft.push([0.0; 6]);
        self.radius.push(radius);
        self.inv_mass.push(1.0 / mass);
        self.inv_inertia.push(1.0 / (0.4 * mass * radius * radius));
        self.species.push(species);
        self.tag.push(tag);
        self.wall_xi.push([0.0; 9]);
        self.wall_on.push(0);
    }

    /// Rebuilds `wall_on` from the histories (after reading a checkpoint).
    pub fn refresh_wall_flags(&mut self) {
        self.wall_on = self
            .wall_xi
            .iter()
            .map(|h| {
                (0..3)
                    .filter(|&s| h[3 * s..3 * s + 3].iter().any(|&v| v != 0.0))
                    .fold(0u8, |a, s| a | (1 << s))
            })
            .collect();
    }

    /// Mass of slot i, kg.
    pub fn mass(&self, i: usize) -> f64 {
        1.0 / self.inv_mass[i]
    }

    /// Reorders every array so that new slot k holds old slot `order[k]`.
    /// `back` is a second buffer whose capacity is reused (double
    /// buffering), so that a rebuild allocates nothing once warm.
    pub fn permute(&mut self, order: &[u32], back: &mut Particles) {
        fn gather<T: Copy>(src: &[T], order: &[u32], dst: &mut Vec<T>) {
            dst.clear();
            dst.extend(order.iter().map(|&k| src[k as usize]));
        }
        gather(&self.pos, order, &mut back.pos);
        gather(&self.vel, order, &mut back.vel);
        gather(&self.omega, order, &mut back.omega);
        gather(&self.ft, order, &mut back.ft);
        gather(&self.radius, order, &mut back.radius);
        gather(&self.inv_mass, order, &mut back.inv_mass);
        gather(&self.inv_inertia, order, &mut back.inv_inertia);
        gather(&self.species, order, &mut back.species);
        gather(&self.tag, order, &mut back.tag);
        gather(&self.wall_xi, order, &mut back.wall_xi);
        gather(&self.wall_on, order, &mut back.wall_on);
        std::mem::swap(self, back);
    }
}

/// The particle state the time loop works on, one 4-row per slot and
/// quantity, so that the pair loop loads a particle's position and radius
/// (or velocity and inverse inertia, or angular velocity) in one go:
/// `x[i]` = (x, y, z, R), `v[i]` = (v_x, v_y, v_z, 1/I), `w[i]` = (w_x,
/// w_y, w_z, 0). [`Rows::pack`] copies them from [`Particles`] and
/// [`Rows::unpack`] back; in between the time loop owns the motion.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Rows {
    /// (x, y, z, R), m.
    pub x: Vec<[f64; 4]>,
    /// (v_x, v_y, v_z, 1/I), SI.
    pub v: Vec<[f64; 4]>,
    /// (w_x, w_y, w_z, 0), rad/s.
    pub w: Vec<[f64; 4]>,
    /// Per species: (R, 1/I) when all its particles share them (as the
    /// scenes' species do), else None for every species.
    pub(crate) per_species: Option<Vec<[f64; 2]>>,
}

impl Rows {
    /// The rows of `p` (reusing the buffers).
    pub fn pack(&mut self, p: &Particles) {
        fn fill(dst: &mut Vec<[f64; 4]>, a: &[[f64; 3]], b: impl Iterator<Item = f64>) {
            dst.clear();
            dst.extend(a.iter().zip(b).map(|(a, b)| [a[0], a[1], a[2], b]));
        }
        fill(&mut self.x, &p.pos, p.radius.iter().copied());
        fill(&mut self.v, &p.vel, p.inv_inertia.iter().copied());
        fill(&mut self.w, &p.omega, std::iter::repeat(0.0));
        let mut per: Vec<Option<[f64; 2]>> = vec![];
        let mut same = !p.is_empty();
        for ((&s, &r), &ii) in p.species.iter().zip(&p.radius).zip(&p.inv_inertia) {
            let s = s as usize;
            if per.len() <= s {
                per.resize(s + 1, None);
            }
            match per[s] {
                None => per[s] = Some([r, ii]),
                Some(e) => same &= e[0].to_bits() == r.to_bits() && e[1].to_bits() == ii.to_bits(),
            }
        }
        // (a species without particles gets (1, 1): no pair reads it)
        self.per_species = same.then(|| per.iter().map(|e| e.unwrap_or([1.0; 2])).collect());
    }

    /// Copies the motion (positions, velocities, angular velocities) back
    /// into `p`.
    pub fn unpack(&self, p: &mut Particles) {
        assert!(
            self.x.len() == p.len() && self.v.len() == p.len() && self.w.len() == p.len(),
            "the rows are not those of these particles"
        );
        for (d, s) in [
            (&mut p.pos, &self.x),
            (&mut p.vel, &self.v),
            (&mut p.omega, &self.w),
        ] {
            for (d, s) in d.iter_mut().zip(s) {
                *d = [s[0], s[1], s[2]];
            }
        }
    }

    /// Number of slots.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// True when there are none.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }
}

/// Read access to the rows of [`Rows`] (one array of them) without a
/// reference to the whole array: each read makes a reference to the one
/// row it reads. On several threads, the team's finish stage writes the
/// rows of a block while the force stage of another thread still reads
/// other blocks' rows; a `&[[f64; 4]]` over all rows would then assert
/// that none of them changes while it lives.
#[derive(Clone, Copy)]
pub(crate) struct RowView<'a> {
    ptr: *const [f64; 4],
    len: usize,
    _rows: std::marker::PhantomData<&'a [[f64; 4]]>,
}

// SAFETY: a view reads rows only (as a shared slice would); which rows a
// thread may read while another writes is the team loop's protocol.
unsafe impl Send for RowView<'_> {}
unsafe impl Sync for RowView<'_> {}

impl<'a> RowView<'a> {
    /// A view of `rows`.
    pub(crate) fn new(rows: &'a [[f64; 4]]) -> Self {
        RowView {
            ptr: rows.as_ptr(),
            len: rows.len(),
            _rows: std::marker::PhantomData,
        }
    }

    /// A view of the `len` rows at `ptr`.
    ///
    /// # Safety
    /// They stay allocated for `'a`, and a row is not written while a read
    /// of it (a reference the view returns) is in use.
    pub(crate) unsafe fn from_raw(ptr: *const [f64; 4], len: usize) -> Self {
        RowView {
            ptr,
            len,
            _rows: std::marker::PhantomData,
        }
    }

    /// Number of rows.
    pub(crate) fn len(&self) -> usize {
        self.len
    }

    /// Row `i`, unchecked.
    ///
    /// # Safety
    /// `i < self.len()`.
    #[inline(always)]
    pub(crate) unsafe fn get_unchecked(&self, i: usize) -> &'a [f64; 4] {
        debug_assert!(i < self.len);
        // SAFETY: the caller's (the row is in bounds).
        unsafe { &*self.ptr.add(i) }
    }
}

impl<'a> std::ops::Index<usize> for RowView<'a> {
    type Output = [f64; 4];
    #[inline(always)]
    fn index(&self, i: usize) -> &[f64; 4] {
        assert!(i < self.len, "row {i} of {}", self.len);
        // SAFETY: in bounds (checked).
        unsafe { self.get_unchecked(i) }
    }
}
