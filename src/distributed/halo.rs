//! The halo: copies of other ranks' particles within reach of this rank's.

use super::codec::{Reader, Writer};
use crate::boundary::BoundaryHandler;
use crate::comm::Communicator;
use crate::error::{BoundaryError, CommError};
use crate::particles::keyed::{image_key, particle_key};
use crate::particles::{GhostOrigin, GhostParticle, ParticleSystem};
use crate::real::{Real, lit, to_f64};
use nalgebra::SVector;

/// The boundary of one rank's part of a distributed run: every particle of
/// another rank (or periodic image of one, or of this rank's own) that can
/// pair with a particle of this rank, as a ghost.
///
/// Which particles: rank $r$'s fluid lies in the box $B\_r$ of its positions
/// and has smoothing lengths up to $H\_r$; particle $j$ (or its image at
/// $y\_j$) can pair with one of them only if the distance from $y\_j$ to
/// $B\_r$ is below $k (h\_j + H\_r)/2$, $k$ the kernel's support. Every rank
/// sends each other rank the particles that pass this test, with their
/// order keys (`SumOrder::ById`), so the ghosts of a rank are a superset of
/// what its pairs need, wherever the cut between ranks lies.
///
/// Three exchanges per evaluation, one at each point where the serial
/// engine updates ghosts: positions and states before the neighbour search
/// ([`update_positions`](BoundaryHandler::update_positions)), densities,
/// pressures and smoothing lengths once summed
/// ([`update_states`](BoundaryHandler::update_states)), and the
/// reconstructed slopes ([`share_slopes`](BoundaryHandler::share_slopes));
/// a fourth agrees on the time step. Every message starts with a status
/// byte: a rank that failed between two exchanges takes part in the next
/// one with its status set ([`Halo::fail_step`]), and every rank stops
/// there with [`BoundaryError::RankFailed`], so none waits for ever.
///
/// Periodic axes are the halo's own (a periodic box cut among ranks has
/// images across ranks); walls and dummy particles are not available in
/// distributed runs yet.
///
/// Given the domains' boxes ([`Decomposition::bounds`](crate::decomp::Decomposition::bounds)),
/// each position exchange also checks that no domain is narrower than the
/// halo's reach $k \max\_j h\_j$ along an axis on which a domain lies
/// beyond it ([`BoundaryError::HaloBeyondNeighbour`], on every rank alike):
/// so a halo reaches at most into the domains next to a rank's own, and a
/// particle that moves further than that in one step is caught as it
/// migrates.
#[derive(Debug)]
pub struct Halo<const D: usize, C: Communicator, T: Real = f64> {
    comm: C,
    periodic: [Option<(T, T)>; D],
    support: T,
    /// Per rank, what this rank sends it: (fluid index, periodic shift per axis).
    sends: Vec<Vec<(u32, [i8; D])>>,
    /// Ghosts before this index are this rank's own images (of `images`).
    first_remote: usize,
    images: Vec<(u32, [i8; D])>,
    /// Copies received from each rank at the last position exchange.
    received: Vec<usize>,
    bytes_sent: u64,
    exchanges: u64,
    /// The domains' boxes (empty: unknown, no checks).
    domains: Vec<([f64; D], [f64; D])>,
    /// The reach of the last position exchange: support times the largest h.
    reach: f64,
    /// Set while a distributed run is being built: dropping the halo then
    /// (its rank failed on its own) tells the other ranks at their next exchange.
    armed: bool,
}

impl<const D: usize, C: Communicator, T: Real> Drop for Halo<D, C, T> {
    fn drop(&mut self) {
        if self.armed {
            self.armed = false;
            self.fail_step();
        }
    }
}

impl<const D: usize, C: Communicator, T: Real> Halo<D, C, T> {
    /// The halo of this rank of `comm`, open on every axis.
    pub fn new(comm: C) -> Self {
        Self {
            comm,
            periodic: [None; D],
            support: T::zero(),
            sends: Vec::new(),
            first_remote: 0,
            images: Vec::new(),
            received: Vec::new(),
            bytes_sent: 0,
            exchanges: 0,
            domains: Vec::new(),
            reach: 0.0,
            armed: false,
        }
    }

    /// The halo of this rank of `comm` for a box boundary: its periodic
    /// axes periodic, its open axes open; an axis closed by a wall or dummy
    /// particles is [`BoundaryError::NotDistributed`].
    pub fn for_box(comm: C, boundary: &crate::boundary::BoxBoundary<D, T>) -> Result<Self, BoundaryError> {
        let mut halo = Self::new(comm);
        for axis in 0..D {
            if boundary.is_closed(axis) {
                return Err(BoundaryError::NotDistributed { axis, boundary: boundary.name() });
            }
            if let Some((lo, hi)) = boundary.periodic_interval(axis) {
                halo = halo.periodic(axis, lo, hi)?;
            }
        }
        Ok(halo)
    }

    /// Makes `axis` periodic on $\[lo, hi)$.
    pub fn periodic(mut self, axis: usize, lo: T, hi: T) -> Result<Self, BoundaryError> {
        if axis >= D {
            return Err(BoundaryError::InvalidAxis { boundary: "halo", axis, dim: D, reason: "no such axis" });
        }
        if !(lo.is_finite() && hi.is_finite() && lo < hi) {
            return Err(BoundaryError::InvalidInterval { boundary: "periodic", axis, lo: to_f64(lo), hi: to_f64(hi) });
        }
        self.periodic[axis] = Some((lo, hi));
        Ok(self)
    }

    /// The communicator.
    pub fn comm(&mut self) -> &mut C {
        &mut self.comm
    }

    /// Bytes this rank has sent to other ranks so far (halo messages only).
    pub fn bytes_sent(&self) -> u64 {
        self.bytes_sent
    }

    /// Collective exchanges so far.
    pub fn exchanges(&self) -> u64 {
        self.exchanges
    }

    /// Copies of other ranks' particles held now.
    pub fn remote_count(&self) -> usize {
        self.received.iter().sum()
    }

    /// Takes part in the exchange the other ranks are in, with this rank's
    /// failure flagged: call it when this rank's step failed on its own, so
    /// that every other rank stops with [`BoundaryError::RankFailed`]
    /// instead of waiting.
    pub fn fail_step(&mut self) {
        let size = self.comm.size();
        let _ = self.comm.exchange(vec![vec![1u8]; size]);
    }

    /// Arms or disarms the failure signal on drop (see the field).
    pub(crate) fn set_armed(&mut self, armed: bool) {
        self.armed = armed;
    }

    /// Sets the domains' boxes, `None` if the decomposition has none.
    pub(crate) fn set_domains(&mut self, domains: Option<Vec<([f64; D], [f64; D])>>) {
        self.domains = domains.unwrap_or_default();
    }

    /// Whether the domains of ranks `a` and `b` lie within the halo's reach
    /// of each other (across periodic axes too); true if the domains are unknown.
    pub(crate) fn within_reach(&self, a: usize, b: usize) -> bool {
        let (Some(da), Some(db)) = (self.domains.get(a), self.domains.get(b)) else { return true };
        let mut d2 = 0.0;
        for axis in 0..D {
            let (mut a, mut b) = ((da.0[axis], da.1[axis]), (db.0[axis], db.1[axis]));
            let period = self.periodic[axis].map(|(lo, hi)| {
                // On a periodic axis the unbounded sides end at the period's ends.
                let (lo, hi) = (to_f64(lo), to_f64(hi));
                (a, b) = ((a.0.max(lo), a.1.min(hi)), (b.0.max(lo), b.1.min(hi)));
                hi - lo
            });
            let gap = |shift: f64| (b.0 + shift - a.1).max(a.0 - b.1 - shift).max(0.0);
            let g = period.map_or(gap(0.0), |p| gap(0.0).min(gap(p)).min(gap(-p)));
            d2 += g * g;
        }
        d2 < self.reach * self.reach
    }

    /// [`BoundaryError::HaloBeyondNeighbour`] for the first domain narrower
    /// than the reach along an axis on which another domain lies beyond it:
    /// one with both sides cut, or one side on a periodic axis (the width
    /// then taken to the period's end).
    fn check_domains(&self) -> Result<(), BoundaryError> {
        for (rank, (lo, hi)) in self.domains.iter().enumerate() {
            for axis in 0..D {
                let (mut a, mut b) = (lo[axis], hi[axis]);
                match self.periodic[axis] {
                    _ if a.is_finite() && b.is_finite() => {}
                    Some((plo, phi)) if a.is_finite() || b.is_finite() => {
                        a = a.max(to_f64(plo));
                        b = b.min(to_f64(phi));
                    }
                    _ => continue,
                }
                let width = b - a;
                if width < self.reach {
                    return Err(BoundaryError::HaloBeyondNeighbour { rank, axis, width, reach: self.reach });
                }
            }
        }
        Ok(())
    }

    /// One collective exchange of `payloads` (one per rank) behind a status
    /// byte; the first failed rank's flag stops every rank.
    pub(crate) fn collective(&mut self, payloads: Vec<Vec<u8>>) -> Result<Vec<Vec<u8>>, BoundaryError> {
        let me = self.comm.rank();
        let mut out = Vec::with_capacity(payloads.len());
        for (r, p) in payloads.into_iter().enumerate() {
            let mut m = Vec::with_capacity(p.len() + 1);
            m.push(0u8);
            m.extend_from_slice(&p);
            if r != me {
                self.bytes_sent += m.len() as u64;
            }
            out.push(m);
        }
        self.exchanges += 1;
        let received = self.comm.exchange(out).map_err(BoundaryError::Communication)?;
        if let Some(rank) = received.iter().position(|m| m.first() != Some(&0)) {
            // Another rank's failure: this rank has nothing to signal.
            self.armed = false;
            return Err(BoundaryError::RankFailed { rank });
        }
        Ok(received.into_iter().map(|mut m| m.split_off(1)).collect())
    }

    /// One exchange of what `write` writes for each entry of every rank's
    /// send list (fluid index, periodic shift).
    fn send_each(&mut self, write: impl Fn(&mut Writer, usize, &[i8; D])) -> Result<Vec<Vec<u8>>, BoundaryError> {
        let payloads = self
            .sends
            .iter()
            .map(|list| {
                let mut w = Writer::default();
                for &(j, s) in list {
                    write(&mut w, j as usize, &s);
                }
                w.0
            })
            .collect();
        self.collective(payloads)
    }

    /// The same `payload` to every rank; what each sent back.
    pub(crate) fn broadcast(&mut self, payload: Vec<u8>) -> Result<Vec<Vec<u8>>, BoundaryError> {
        let size = self.comm.size();
        self.collective(vec![payload; size])
    }

    /// Every rank's fluid box and largest smoothing length (an empty rank:
    /// an empty box, which nothing reaches).
    fn boxes(&mut self, sys: &ParticleSystem<D, T>) -> Result<Vec<RankBox<D, T>>, BoundaryError> {
        let mut b = RankBox::<D, T> {
            lo: SVector::repeat(lit(f64::INFINITY)),
            hi: SVector::repeat(lit(f64::NEG_INFINITY)),
            h: T::zero(),
        };
        for (x, &h) in sys.positions().iter().zip(sys.smoothing_lengths()) {
            b.lo = b.lo.inf(x);
            b.hi = b.hi.sup(x);
            b.h = b.h.max(h);
        }
        let mut w = Writer::default();
        w.vector(&b.lo);
        w.vector(&b.hi);
        w.real(b.h);
        let all = self.broadcast(w.0)?;
        all.iter()
            .enumerate()
            .map(|(rank, m)| {
                let mut r = Reader::new(m, rank);
                Ok(RankBox { lo: r.vector()?, hi: r.vector()?, h: r.real()? })
            })
            .collect::<Result<_, CommError>>()
            .map_err(BoundaryError::Communication)
    }

    /// The periodic shifts of a particle at `x` that can reach across a
    /// face (within `reach` of it): up from near the lower end, down from
    /// near the upper, every combination over the periodic axes.
    fn shifts(&self, x: &SVector<T, D>, reach: T, out: &mut Vec<[i8; D]>) {
        out.clear();
        out.push([0; D]);
        for axis in 0..D {
            let Some((lo, hi)) = self.periodic[axis] else { continue };
            let count = out.len();
            for (near, o) in [(x[axis] - lo < reach, 1i8), (hi - x[axis] < reach, -1i8)] {
                if near {
                    for k in 0..count {
                        let mut s = out[k];
                        s[axis] = o;
                        out.push(s);
                    }
                }
            }
        }
    }
}

/// `x` shifted by whole periods on the `periodic` axes (the serial
/// periodic boundary's arithmetic, so images agree bitwise).
fn shifted<const D: usize, T: Real>(
    periodic: &[Option<(T, T)>; D],
    x: &SVector<T, D>,
    shift: &[i8; D],
) -> SVector<T, D> {
    let mut y = *x;
    for axis in 0..D {
        if let Some((lo, hi)) = periodic[axis] {
            match shift[axis] {
                1 => y[axis] += hi - lo,
                -1 => y[axis] -= hi - lo,
                _ => {}
            }
        }
    }
    y
}

/// One rank's fluid box and largest smoothing length.
#[derive(Clone, Copy, Debug)]
struct RankBox<const D: usize, T: Real> {
    lo: SVector<T, D>,
    hi: SVector<T, D>,
    h: T,
}

impl<const D: usize, T: Real> RankBox<D, T> {
    /// The squared distance from `y` to the box (zero inside; infinite for
    /// an empty box).
    fn distance2(&self, y: &SVector<T, D>) -> T {
        let mut d2 = T::zero();
        for k in 0..D {
            if self.lo[k] > self.hi[k] {
                return lit(f64::INFINITY);
            }
            let d = if y[k] < self.lo[k] {
                self.lo[k] - y[k]
            } else if y[k] > self.hi[k] {
                y[k] - self.hi[k]
            } else {
                T::zero()
            };
            d2 += d * d;
        }
        d2
    }
}

impl<const D: usize, C: Communicator, T: Real> BoundaryHandler<D, T> for Halo<D, C, T> {
    fn name(&self) -> &'static str {
        if self.periodic.iter().any(Option::is_some) { "halo+periodic" } else { "halo" }
    }

    fn init(&mut self, sys: &mut ParticleSystem<D, T>, support: T) -> Result<(), BoundaryError> {
        self.support = support;
        for (axis, rule) in self.periodic.iter().enumerate() {
            if let Some((lo, hi)) = *rule {
                for (index, x) in sys.positions().iter().enumerate() {
                    if !(x[axis] >= lo && x[axis] < hi) {
                        return Err(BoundaryError::Outside {
                            boundary: "periodic",
                            particle: index,
                            axis,
                            position: to_f64(x[axis]),
                            lo: to_f64(lo),
                            hi: to_f64(hi),
                        });
                    }
                }
            }
        }
        self.update_positions(sys, 0.0)
    }

    fn update_positions(&mut self, sys: &mut ParticleSystem<D, T>, _time: f64) -> Result<(), BoundaryError> {
        let (me, size) = (self.comm.rank(), self.comm.size());
        sys.ghosts_mut().clear();
        let boxes = self.boxes(sys)?;
        let h_all = boxes.iter().fold(T::zero(), |a, b| a.max(b.h));
        self.reach = to_f64(self.support * h_all);
        self.check_domains()?;
        let half = lit::<T>(0.5);
        self.sends.resize_with(size, Vec::new);
        self.sends.iter_mut().for_each(Vec::clear);
        self.images.clear();
        let mut shifts = Vec::new();
        let n = sys.len();
        for j in 0..n {
            let (x, h) = (sys.x[j], sys.h[j]);
            self.shifts(&x, self.support * half * (h + h_all), &mut shifts);
            for s in &shifts {
                let y = shifted(&self.periodic, &x, s);
                for (r, b) in boxes.iter().enumerate() {
                    if r == me && *s == [0; D] {
                        continue;
                    }
                    let reach = self.support * half * (h + b.h);
                    if b.distance2(&y) < reach * reach {
                        if r == me {
                            self.images.push((j as u32, *s));
                        } else {
                            self.sends[r].push((j as u32, *s));
                        }
                    }
                }
            }
        }
        for &(j, s) in &self.images {
            let mut g = sys.particle(j as usize);
            g.x = shifted(&self.periodic, &g.x, &s);
            sys.ghosts_mut().push(g, GhostOrigin::Image { source: j, mirrored: 0 });
        }
        self.first_remote = self.images.len();
        let (periodic, ids) = (self.periodic, &sys.id);
        let received = self.send_each(|w, j, s| {
            let mut p = sys.particle(j);
            let y = shifted(&periodic, &p.x, s);
            w.u64(image_key(particle_key(ids[j]), &p.x, &y, 0));
            p.x = y;
            write_state(w, &p);
        })?;
        self.received.clear();
        for (rank, m) in received.iter().enumerate() {
            let mut r = Reader::new(m, rank);
            let mut count = 0;
            while !r.is_done() {
                let key = r.u64().map_err(BoundaryError::Communication)?;
                let g = read_state(&mut r).map_err(BoundaryError::Communication)?;
                sys.ghosts_mut().push(g, GhostOrigin::Remote { key });
                count += 1;
            }
            self.received.push(count);
        }
        Ok(())
    }

    fn update_states(&mut self, sys: &mut ParticleSystem<D, T>, _time: f64) -> Result<(), BoundaryError> {
        for (k, &(j, _)) in self.images.iter().enumerate() {
            let mut g = sys.particle(j as usize);
            g.x = sys.ghosts_mut().get(k).x;
            sys.ghosts_mut().set(k, g);
        }
        let received = self.send_each(|w, j, _| write_thermo(w, &sys.particle(j)))?;
        let mut k = self.first_remote;
        for (rank, m) in received.iter().enumerate() {
            let mut r = Reader::new(m, rank);
            for _ in 0..self.received[rank] {
                let mut g = sys.ghosts_mut().get(k);
                read_thermo(&mut r, &mut g).map_err(BoundaryError::Communication)?;
                sys.ghosts_mut().set(k, g);
                k += 1;
            }
        }
        Ok(())
    }

    fn share_slopes(
        &mut self,
        sys: &ParticleSystem<D, T>,
        fields: usize,
        slopes: &mut [SVector<T, D>],
    ) -> Result<(), BoundaryError> {
        let shared: &[SVector<T, D>] = slopes;
        let received =
            self.send_each(|w, j, _| shared[j * fields..(j + 1) * fields].iter().for_each(|g| w.vector(g)))?;
        let mut slot = sys.len() + self.first_remote;
        for (rank, m) in received.iter().enumerate() {
            let mut r = Reader::new(m, rank);
            for _ in 0..self.received[rank] {
                for f in 0..fields {
                    slopes[slot * fields + f] = r.vector().map_err(BoundaryError::Communication)?;
                }
                slot += 1;
            }
        }
        Ok(())
    }

    fn end_step(&mut self, sys: &mut ParticleSystem<D, T>) {
        for (axis, rule) in self.periodic.iter().enumerate() {
            if let Some((lo, hi)) = *rule {
                for x in sys.fluid_positions_mut() {
                    x[axis] = crate::boundary::wrap(x[axis], lo, hi);
                }
            }
        }
    }

    fn agree_time_step(&mut self, dt: f64) -> Result<f64, BoundaryError> {
        let all = self.broadcast(dt.to_le_bytes().to_vec())?;
        let mut min = dt;
        for (rank, m) in all.iter().enumerate() {
            let v: f64 = Reader::new(m, rank).real().map_err(BoundaryError::Communication)?;
            if v.is_nan() || v < min {
                min = v;
            }
        }
        Ok(min)
    }
}

/// A particle's full state as sent: position, velocity, mass, density,
/// internal energy, pressure, smoothing length.
pub(crate) fn read_state<const D: usize, T: Real>(r: &mut Reader<'_>) -> Result<GhostParticle<D, T>, CommError> {
    Ok(GhostParticle {
        x: r.vector()?,
        v: r.vector()?,
        m: r.real()?,
        rho: r.real()?,
        e: r.real()?,
        p: r.real()?,
        h: r.real()?,
    })
}

/// What changes of a particle after its position: velocity, density,
/// internal energy, pressure, smoothing length.
fn write_thermo<const D: usize, T: Real>(w: &mut Writer, p: &GhostParticle<D, T>) {
    w.vector(&p.v);
    w.real(p.rho);
    w.real(p.e);
    w.real(p.p);
    w.real(p.h);
}

/// Reads what [`write_thermo`] writes into `g`.
fn read_thermo<const D: usize, T: Real>(r: &mut Reader<'_>, g: &mut GhostParticle<D, T>) -> Result<(), CommError> {
    g.v = r.vector()?;
    g.rho = r.real()?;
    g.e = r.real()?;
    g.p = r.real()?;
    g.h = r.real()?;
    Ok(())
}

/// Writes what [`read_state`] reads.
pub(crate) fn write_state<const D: usize, T: Real>(w: &mut Writer, p: &GhostParticle<D, T>) {
    w.vector(&p.x);
    w.vector(&p.v);
    w.real(p.m);
    w.real(p.rho);
    w.real(p.e);
    w.real(p.p);
    w.real(p.h);
}
