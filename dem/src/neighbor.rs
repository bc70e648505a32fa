//! Neighbour search: a cell list that also orders the particles in space,
//! and a Verlet list with a skin, rebuilt when some particle has moved more
//! than half the skin since the last build.
//!
//! The distance travelled is bounded by the largest speed times the time
//! since the build (the integrator reports the speed), so that no pass over
//! the positions is needed to decide on a rebuild. After moving particles by
//! hand, set `force_rebuild`.
//!
//! The list is a *half* list (each pair once, j > i) in compressed rows:
//! the neighbours of slot i are `nbr[offsets[i]..offsets[i + 1]]`. Slots are
//! grouped in fixed blocks of [`BLOCK`] particles; the force stage runs the
//! blocks in parallel, and the reaction on a j in a later block is added
//! after them (see [`crate::forces`]). Because the blocks do not depend on
//! the number of threads, neither does the order of any floating-point sum.

use crate::state::Particles;

/// Particles per block of the force stage (fixed: results must not depend on
/// the thread count).
pub const BLOCK: usize = 128;

/// Entries of (0, 0) after the pairs of [`NeighborList::pair`].
pub(crate) const PAIR_PAD: usize = 3;

/// A cell list and Verlet list over an axis-aligned box.
#[derive(Debug, Clone)]
pub struct NeighborList {
    /// Verlet skin, m.
    pub skin_m: f64,
    lo: [f64; 3],
    inv_h: f64,
    dims: [usize; 3],
    cell: Vec<u32>,
    cell_start: Vec<u32>,
    order: Vec<u32>,
    /// Row offsets into `nbr`, one per slot plus one.
    pub(crate) offsets: Vec<u32>,
    /// Neighbour slots (j > i).
    pub(crate) nbr: Vec<u32>,
    /// `(i << 32) | j` of each pair of `nbr`, in list order (so that the
    /// force stage runs one flat loop), then [`PAIR_PAD`] copies of (0, 0)
    /// (so that it reads four pairs at a time past a row's end).
    pub(crate) pair: Vec<u64>,
    /// Per block t: the first block with a listed pair (i, j) whose j lies
    /// in t (it reads t's rows, and may leave reactions for t), at most t.
    pub(crate) first_reader: Vec<u32>,
    /// Upper bound on how far any particle has moved since the build, m.
    pub travel_m: f64,
    n_built: usize,
    back: Particles,
    /// Number of builds so far.
    pub builds: u64,
    /// Rebuild at the next update whatever the displacements.
    pub force_rebuild: bool,
}

impl NeighborList {
    /// A list over the box `lo..hi` for particles of radius at most `r_max`.
    pub fn new(lo: [f64; 3], hi: [f64; 3], r_max: f64, skin_m: f64) -> NeighborList {
        let h = 2.0 * r_max + skin_m;
        let dims = [0, 1, 2].map(|k| (((hi[k] - lo[k]) / h).floor() as usize).max(1));
        // Cells at least h wide: stretch them to tile the box exactly.
        let inv_h = (0..3)
            .map(|k| dims[k] as f64 / (hi[k] - lo[k]))
            .fold(f64::INFINITY, f64::min);
        NeighborList {
            skin_m,
            lo,
            inv_h,
            dims,
            cell: vec![],
            cell_start: vec![0; dims[0] * dims[1] * dims[2] + 1],
            order: vec![],
            offsets: vec![],
            nbr: vec![],
            pair: vec![],
            first_reader: vec![],
            travel_m: 0.0,
            n_built: 0,
            back: Particles::default(),
            builds: 0,
            force_rebuild: true,
        }
    }

    /// Number of blocks for `n` particles.
    pub fn blocks(n: usize) -> usize {
        n.div_ceil(BLOCK)
    }

    /// The particle count of the last build (every index of the list is below it).
    pub fn built_for(&self) -> usize {
        self.n_built
    }

    /// Records that no particle moved more than `d` metres (a step).
    pub fn moved(&mut self, d: f64) {
        self.travel_m += d;
    }

    /// True when the list must be rebuilt: forced, the particle count
    /// changed, or a particle may have moved more than half the skin.
    pub fn needs_rebuild(&self, p: &Particles) -> bool {
        self.force_rebuild || self.n_built != p.len() || 2.0 * self.travel_m > self.skin_m
    }

    fn cell_coords(&self, x: &[f64; 3]) -> [usize; 3] {
        [0, 1, 2].map(|k| {
            let c = ((x[k] - self.lo[k]) * self.inv_h).floor();
            (c.max(0.0) as usize).min(self.dims[k] - 1)
        })
    }

    /// Sorts the particles by cell (a stable counting sort, so the order is
    /// a function of the state alone) and builds the Verlet list.
    pub fn rebuild(&mut self, p: &mut Particles) {
        let n = p.len();
        let [nx, ny, nz] = self.dims;
        let ncell = nx * ny * nz;
        self.cell.clear();
        for x in &p.pos {
            let [ix, iy, iz] = self.cell_coords(x);
            self.cell.push(((iz * ny + iy) * nx + ix) as u32);
        }
        self.cell_start.clear();
        self.cell_start.resize(ncell + 1, 0);
        for &c in &self.cell {
            self.cell_start[c as usize + 1] += 1;
        }
        for c in 0..ncell {
            self.cell_start[c + 1] += self.cell_start[c];
        }
        self.order.clear();
        self.order.resize(n, 0);
        {
            // Stable placement: fill each cell in the current slot order.
            let mut next: Vec<u32> = self.cell_start[..ncell].to_vec();
            for (i, &c) in self.cell.iter().enumerate() {
                self.order[next[c as usize] as usize] = i as u32;
                next[c as usize] += 1;
            }
        }
        p.permute(&self.order, &mut self.back);

        // Half list: the own cell (j > i) and the 13 cells after it in the
        // linear order. The particles lie in cell order, so the list is
        // built cell by cell, with the ranges of the 13 cells found once
        // per cell; the pairs come in slot order, then stencil order, then
        // j (the order the force stage sums them in).
        const STENCIL: [(i64, i64, i64); 13] = [
            (0, 0, 1),
            (0, 1, -1),
            (0, 1, 0),
            (0, 1, 1),
            (1, -1, -1),
            (1, -1, 0),
            (1, -1, 1),
            (1, 0, -1),
            (1, 0, 0),
            (1, 0, 1),
            (1, 1, -1),
            (1, 1, 0),
            (1, 1, 1),
        ];
        self.offsets.clear();
        self.nbr.clear();
        self.pair.clear();
        self.offsets.push(0);
        let skin = self.skin_m;
        let (pos, radius) = (&p.pos[..n], &p.radius[..n]);
        let mut ranges = [(0usize, 0usize); 13];
        for iz in 0..nz {
            for iy in 0..ny {
                for ix in 0..nx {
                    let c = (iz * ny + iy) * nx + ix;
                    let (cs, ce) = (self.cell_start[c] as usize, self.cell_start[c + 1] as usize);
                    if cs == ce {
                        continue;
                    }
                    let mut nr = 0;
                    for (dz, dy, dx) in STENCIL {
                        let (jx, jy, jz) = (ix as i64 + dx, iy as i64 + dy, iz as i64 + dz);
                        if jx < 0 || jy < 0 || jx >= nx as i64 || jy >= ny as i64 || jz >= nz as i64
                        {
                            continue;
                        }
                        let d = ((jz as usize * ny + jy as usize) * nx) + jx as usize;
                        let (s, e) = (self.cell_start[d] as usize, self.cell_start[d + 1] as usize);
                        if s < e {
                            ranges[nr] = (s, e);
                            nr += 1;
                        }
                    }
                    for i in cs..ce {
                        let xi = pos[i];
                        let ri = radius[i];
                        for &(s, e) in std::iter::once(&(i + 1, ce)).chain(&ranges[..nr]) {
                            for (j, (xj, rj)) in pos[s..e].iter().zip(&radius[s..e]).enumerate() {
                                let d = [xj[0] - xi[0], xj[1] - xi[1], xj[2] - xi[2]];
                                let cut = ri + rj + skin;
                                if d[0] * d[0] + d[1] * d[1] + d[2] * d[2] < cut * cut {
                                    let j = s + j;
                                    self.nbr.push(j as u32);
                                    self.pair.push(((i as u64) << 32) | j as u64);
                                }
                            }
                        }
                        self.offsets.push(self.nbr.len() as u32);
                    }
                }
            }
        }
        self.pair.extend([0; PAIR_PAD]);
        self.first_reader.clear();
        self.first_reader.extend(0..Self::blocks(n) as u32);
        for i in 0..n {
            let row = &self.nbr[self.offsets[i] as usize..self.offsets[i + 1] as usize];
            for &j in row {
                let t = j as usize / BLOCK;
                self.first_reader[t] = self.first_reader[t].min((i / BLOCK) as u32);
            }
        }
        self.travel_m = 0.0;
        self.n_built = n;
        self.builds += 1;
        self.force_rebuild = false;
    }

    /// The neighbours j > i of slot i.
    pub fn neighbours(&self, i: usize) -> &[u32] {
        &self.nbr[self.offsets[i] as usize..self.offsets[i + 1] as usize]
    }

    /// Number of pairs in the list.
    pub fn pairs(&self) -> usize {
        self.nbr.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::SplitMix64;

    #[test]
    fn the_half_list_holds_every_close_pair_once() {
        let mut p = Particles::default();
        let mut rng = SplitMix64::new(7);
        for _ in 0..1500 {
            let x = [
                rng.uniform() * 0.03,
                rng.uniform() * 0.02,
                rng.uniform() * 0.05,
            ];
            p.push(x, 0.001 + 0.0005 * rng.uniform(), 1e-5, 0);
        }
        let mut nl = NeighborList::new([0.0; 3], [0.03, 0.02, 0.05], 0.0015, 0.0004);
        nl.rebuild(&mut p);
        let mut listed = std::collections::HashSet::new();
        for i in 0..p.len() {
            for &j in &nl.nbr[nl.offsets[i] as usize..nl.offsets[i + 1] as usize] {
                assert!(j as usize > i);
                assert!(listed.insert((p.tag[i], p.tag[j as usize])));
            }
        }
        let mut brute = 0;
        for i in 0..p.len() {
            for j in i + 1..p.len() {
                let d: f64 = (0..3).map(|k| (p.pos[i][k] - p.pos[j][k]).powi(2)).sum();
                let cut = p.radius[i] + p.radius[j] + 0.0004;
                if d < cut * cut {
                    brute += 1;
                    let (a, b) = (p.tag[i], p.tag[j]);
                    assert!(listed.contains(&(a, b)) || listed.contains(&(b, a)));
                }
            }
        }
        assert_eq!(brute, listed.len());
        assert_eq!(nl.pair.len(), nl.nbr.len() + PAIR_PAD);
        // first_reader: the first block listing a j in each block
        let mut first: Vec<usize> = (0..NeighborList::blocks(p.len())).collect();
        for i in 0..p.len() {
            for &j in nl.neighbours(i) {
                let t = j as usize / BLOCK;
                first[t] = first[t].min(i / BLOCK);
            }
        }
        assert_eq!(
            nl.first_reader,
            first.iter().map(|&b| b as u32).collect::<Vec<_>>()
        );
        assert!(
            first.iter().enumerate().any(|(t, &b)| b < t),
            "lists reach across blocks"
        );
    }
}
