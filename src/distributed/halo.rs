//! The halo: copies of other ranks' particles within reach of this rank's.

use super::codec::{Reader, Writer};
use crate::boundary::domain::{Image, Op, for_each_combination, mirrored};
use crate::boundary::{BoundaryHandler, BoxBoundary};
use crate::comm::Communicator;
use crate::error::{BoundaryError, CommError};
use crate::particles::keyed::{image_key, particle_key};
use crate::particles::{GhostOrigin, GhostParticle, ParticleSystem};
use crate::real::{Real, lit, to_f64};
use crate::scheme::image_slope;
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
/// The box's faces are the halo's own ([`Halo::for_box`]): periodic axes
/// (a periodic box cut among ranks has images across ranks), reflecting
/// walls (a rank's particles near a wall have mirror images, sent on like
/// the particles to every rank within reach) and dummy particles (each rank
/// places those of its own fluid at $t = 0$ and keeps them, sending copies
/// to the ranks they reach). Images and dummies are made with the serial
/// [`BoxBoundary`]'s arithmetic and carry the same order keys, so a
/// distributed run with walls or dummies gives the serial run's bits too.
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
    /// The faces' rules, and the dummy particles of this rank's fluid.
    rules: BoxBoundary<D, T>,
    support: T,
    /// Per rank, what this rank sends it: a fluid particle or a dummy, and
    /// how it is imaged.
    sends: Vec<Vec<Image<D>>>,
    /// Ghosts before this index are this rank's own (of `images`).
    first_remote: usize,
    images: Vec<Image<D>>,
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
    /// Scratch of the position exchange: one source's candidate copies, and
    /// in 1D per rank and side the nearest copies beyond its domain.
    candidates: Vec<Image<D>>,
    nearest: Vec<Vec<(T, Image<D>)>>,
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
            rules: BoxBoundary::new(),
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
            candidates: Vec::new(),
            nearest: Vec::new(),
        }
    }

    /// The halo of this rank of `comm` for a box boundary: its periodic
    /// axes, walls and dummy particles as the serial boundary has them
    /// (its open axes open).
    pub fn for_box(comm: C, boundary: &BoxBoundary<D, T>) -> Result<Self, BoundaryError> {
        let mut halo = Self::new(comm);
        halo.rules = boundary.clone();
        Ok(halo)
    }

    /// Makes `axis` periodic on $\[lo, hi)$.
    pub fn periodic(mut self, axis: usize, lo: T, hi: T) -> Result<Self, BoundaryError> {
        if axis >= D {
            return Err(BoundaryError::InvalidAxis { boundary: "halo", axis, dim: D, reason: "no such axis" });
        }
        self.rules = std::mem::take(&mut self.rules).periodic(axis, lo, hi)?;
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
            let period = self.rules.periodic_interval(axis).map(|(lo, hi)| {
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
                match self.rules.periodic_interval(axis) {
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
    /// send list.
    fn send_each(
        &mut self,
        write: impl Fn(&BoxBoundary<D, T>, &mut Writer, &Image<D>),
    ) -> Result<Vec<Vec<u8>>, BoundaryError> {
        let rules = &self.rules;
        let payloads = self
            .sends
            .iter()
            .map(|list| {
                let mut w = Writer::default();
                list.iter().for_each(|image| write(rules, &mut w, image));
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

    /// The largest $h$ near each face that decides which particles are
    /// imaged across it. In 1D, the one-process boundary's value (the
    /// maximum over the ranks of each rank's, with the strip of the largest
    /// $h$ of all, `h_all`), one more exchange: a 1D line limiter's slopes
    /// see every image on the line, so the images must be exactly one
    /// process's. In more dimensions `h_all` for every face, a superset
    /// that pairs nothing the one-process images do not (the limiters there
    /// see pair neighbours only).
    fn face_h(&mut self, sys: &ParticleSystem<D, T>, time: f64, h_all: T) -> Result<[[T; 2]; D], BoundaryError> {
        if D > 1 || !self.rules.has_imaging_planes() {
            return Ok([[h_all; 2]; D]);
        }
        let local = self.rules.face_h_within(sys, time, h_all);
        let mut w = Writer::default();
        local.iter().flatten().for_each(|&h| w.real(h));
        let all = self.broadcast(w.0)?;
        let mut out = [[T::zero(); 2]; D];
        for (rank, m) in all.iter().enumerate() {
            let mut r = Reader::new(m, rank);
            for face in out.iter_mut().flatten() {
                *face = face.max(r.real().map_err(BoundaryError::Communication)?);
            }
        }
        Ok(out)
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

impl<const D: usize, C: Communicator, T: Real> Halo<D, C, T> {
    /// The source `itself` (its `ops` all [`Op::Keep`]) at `x` with
    /// smoothing length `h`, then its images that can reach across a face:
    /// the serial boundary's choice, with `face_h` (see [`Halo::face_h`]).
    fn images_of(
        &self,
        itself: Image<D>,
        x: &SVector<T, D>,
        h: T,
        face_h: &[[T; 2]; D],
        time: f64,
        out: &mut Vec<Image<D>>,
    ) {
        out.clear();
        out.push(itself);
        if let Some(options) = self.rules.options(x, h, face_h, time) {
            for_each_combination(&options, |pick| {
                out.push(Image { ops: pick.map(|o| o.unwrap_or(Op::Keep)), ..itself });
            });
        }
    }

    /// The state of the copy `image` describes (its position included) and
    /// its order key.
    fn copy_of(
        rules: &BoxBoundary<D, T>,
        sys: &ParticleSystem<D, T>,
        image: &Image<D>,
        time: f64,
    ) -> (GhostParticle<D, T>, u64) {
        let (g, mirrored) = rules.ghost_state(sys, image, time);
        let key = if image.of_dummy {
            rules.dummies()[image.source as usize].key(&image.ops)
        } else {
            let j = image.source as usize;
            image_key(particle_key(sys.id[j]), &sys.x[j], &g.x, mirrored)
        };
        (g, key)
    }
}

impl<const D: usize, C: Communicator, T: Real> BoundaryHandler<D, T> for Halo<D, C, T> {
    fn name(&self) -> &'static str {
        match self.rules.name() {
            "none" => "halo",
            "periodic" => "halo+periodic",
            "wall" => "halo+wall",
            "dummy" => "halo+dummy",
            "dummy+periodic" => "halo+dummy+periodic",
            "wall+periodic" => "halo+wall+periodic",
            "dummy+wall" => "halo+dummy+wall",
            _ => "halo+dummy+wall+periodic",
        }
    }

    /// Checks this rank's fluid against the faces and places the dummy
    /// particles of its own fluid.
    fn init(&mut self, sys: &mut ParticleSystem<D, T>, support: T) -> Result<(), BoundaryError> {
        self.support = support;
        self.rules.prepare(sys, support)?;
        self.update_positions(sys, 0.0)
    }

    fn update_positions(&mut self, sys: &mut ParticleSystem<D, T>, time: f64) -> Result<(), BoundaryError> {
        let (me, size) = (self.comm.rank(), self.comm.size());
        self.rules.check_walls(sys, time)?;
        sys.ghosts_mut().clear();
        let boxes = self.boxes(sys)?;
        let h_all = boxes.iter().fold(T::zero(), |a, b| a.max(b.h));
        self.reach = to_f64(self.support * h_all);
        self.check_domains()?;
        let half = lit::<T>(0.5);
        let face_h = self.face_h(sys, time, h_all)?;
        self.sends.resize_with(size, Vec::new);
        self.sends.iter_mut().for_each(Vec::clear);
        self.images.clear();
        let mut candidates = std::mem::take(&mut self.candidates);
        let mut nearest = std::mem::take(&mut self.nearest);
        nearest.resize_with(if D == 1 { 2 * size } else { 0 }, Vec::new);
        nearest.iter_mut().for_each(Vec::clear);
        let n = sys.len();
        for s in 0..n + self.rules.dummies().len() {
            let of_dummy = s >= n;
            let (source, x, h) = if of_dummy {
                let d = &self.rules.dummies()[s - n];
                ((s - n) as u32, self.rules.dummy_position(d, time), d.h())
            } else {
                (s as u32, sys.x[s], sys.h[s])
            };
            let itself = Image { source, of_dummy, ops: [Op::Keep; D] };
            self.images_of(itself, &x, h, &face_h, time, &mut candidates);
            for image in &candidates {
                let y = self.rules.ghost_state(sys, image, time).0.x;
                let itself = image.ops == [Op::Keep; D];
                for (r, b) in boxes.iter().enumerate() {
                    if r == me && itself && !of_dummy {
                        continue;
                    }
                    let reach = self.support * half * (h + b.h);
                    if b.distance2(&y) < reach * reach {
                        if r == me {
                            self.images.push(*image);
                        } else {
                            self.sends[r].push(*image);
                        }
                    } else if D == 1 && b.lo[0] <= b.hi[0] {
                        let (below, above) = (b.lo[0] - y[0], y[0] - b.hi[0]);
                        let side = usize::from(above > T::zero());
                        nearest_insert(&mut nearest[2 * r + side], below.max(above), *image);
                    }
                }
            }
        }
        // A 1D line limiter's slope depends on the `LINE_REACH` nearest
        // points on each side, which may lie beyond the kernel's reach
        // where the spacing grows faster than h (a rarefaction next to a
        // rank's edge): each rank also gets that many beyond each end.
        for (k, list) in nearest.iter().enumerate() {
            let r = k / 2;
            for &(_, image) in list {
                if r == me { self.images.push(image) } else { self.sends[r].push(image) }
            }
        }
        (self.candidates, self.nearest) = (candidates, nearest);
        for image in &self.images {
            let (g, _) = self.rules.ghost_state(sys, image, time);
            let origin = self.rules.origin(image);
            sys.ghosts_mut().push(g, origin);
        }
        self.first_remote = self.images.len();
        let received = self.send_each(|rules, w, image| {
            let (g, key) = Self::copy_of(rules, sys, image, time);
            w.u64(key);
            write_state(w, &g);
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

    fn update_states(&mut self, sys: &mut ParticleSystem<D, T>, time: f64) -> Result<(), BoundaryError> {
        self.rules.refresh_dummies(sys, time);
        for (k, image) in self.images.iter().enumerate() {
            let (g, _) = self.rules.ghost_state(sys, image, time);
            sys.ghosts_mut().set(k, g);
        }
        let received = self.send_each(|rules, w, image| write_thermo(w, &rules.ghost_state(sys, image, time).0))?;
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
        let received = self.send_each(|_, w, image| {
            let (j, bits) = (image.source as usize, mirrored(&image.ops));
            for f in 0..fields {
                // A dummy's slopes are zero, as in one process.
                let g = if image.of_dummy { SVector::zeros() } else { image_slope(shared[j * fields + f], f, bits) };
                w.vector(&g);
            }
        })?;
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
        self.rules.end_step(sys)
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

/// The points on each side of a 1D domain that a line limiter's slopes
/// need: WENO5's three (see `LineLimiter::REACH`).
const LINE_REACH: usize = 3;

/// Keeps in `list` the [`LINE_REACH`] images of smallest `distance` (sorted).
fn nearest_insert<T: Real, const D: usize>(list: &mut Vec<(T, Image<D>)>, distance: T, image: Image<D>) {
    if list.len() == LINE_REACH && distance >= list[LINE_REACH - 1].0 {
        return;
    }
    let at = list.iter().position(|e| distance < e.0).unwrap_or(list.len());
    list.insert(at, (distance, image));
    list.truncate(LINE_REACH);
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
