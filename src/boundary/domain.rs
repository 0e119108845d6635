//! The general boundary: one rule per axis of a box, images composed at
//! edges and corners.

use super::{BoundaryHandler, Wall};
use crate::dim::root_d;
use crate::error::{BoundaryError, Face};
use crate::particles::keyed::{FIXED_KEYS, particle_key};
use crate::particles::{GhostOrigin, GhostParticle, ParticleSystem};
use crate::real::{Real, lit, to_f64};
use nalgebra::SVector;

/// What closes one end of an axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum End<T: Real> {
    /// A reflecting wall (mirror particles), possibly moving along the axis.
    Mirror(Wall<T>),
    /// Dummy particles beyond a fixed plane at this coordinate.
    Dummy(T),
}

impl<T: Real> End<T> {
    /// The end's coordinate at time `t`.
    fn position(&self, t: f64) -> T {
        match self {
            End::Mirror(w) => w.position(t),
            End::Dummy(x) => *x,
        }
    }
}

/// The rule of one axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum AxisRule<T: Real> {
    /// Nothing: particles may leave freely.
    Open,
    /// Periodic on $\[lo, hi)$.
    Periodic { lo: T, hi: T },
    /// Closed at either end (or both) by a wall or dummy particles.
    Ends { lo: Option<End<T>>, hi: Option<End<T>> },
}

/// How an image is made from its source along one axis.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Op {
    Keep,
    /// Periodic image one period up (of a particle near the lower end).
    Up,
    /// Periodic image one period down.
    Down,
    /// Mirror across the lower end.
    MirrorLo,
    /// Mirror across the upper end.
    MirrorHi,
}

impl Op {
    /// The operation's code in an order key (3 bits an axis; 5 and 6 are
    /// a dummy particle's planes, see [`Dummy::key`]).
    fn code(self) -> u64 {
        match self {
            Op::Keep => 0,
            Op::Up => 1,
            Op::Down => 2,
            Op::MirrorLo => 3,
            Op::MirrorHi => 4,
        }
    }
}

/// Bit `k` set where `ops` mirrors axis `k`.
pub(crate) fn mirrored<const D: usize>(ops: &[Op; D]) -> u8 {
    let mut bits = 0;
    for (axis, op) in ops.iter().enumerate() {
        if matches!(op, Op::MirrorLo | Op::MirrorHi) {
            bits |= 1 << axis;
        }
    }
    bits
}

/// One image: its source (a fluid particle, or a dummy) and the operation on
/// each axis (all [`Op::Keep`]: a dummy itself).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Image<const D: usize> {
    pub source: u32,
    pub of_dummy: bool,
    pub ops: [Op; D],
}

/// A dummy particle: a frozen state, moving at its own velocity from `x0`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Dummy<const D: usize, T: Real> {
    /// The fluid particle whose initial state it holds (its index at $t = 0$).
    source: u32,
    /// Its order key: above every fluid particle's
    /// ([`FIXED_KEYS`]), then its source's id, then per axis the plane it
    /// is mirrored across (5 lower, 6 upper). The same on any rank of a
    /// distributed run, which makes the dummies of a particle there.
    key: u64,
    x0: SVector<T, D>,
    state: GhostParticle<D, T>,
}

impl<const D: usize, T: Real> Dummy<D, T> {
    /// Its smoothing length.
    pub(crate) fn h(&self) -> T {
        self.state.h
    }

    /// The order key of this dummy's image by `ops` (of the dummy itself
    /// when every op is [`Op::Keep`]): the operations on the axes that are
    /// not the dummy's own.
    pub(crate) fn key(&self, ops: &[Op; D]) -> u64 {
        let mut key = self.key;
        for (axis, op) in ops.iter().enumerate() {
            key |= op.code() << (3 * axis);
        }
        key
    }
}

/// A boundary on the faces of an axis-aligned box, each axis with its own
/// rule: open, periodic, or closed at either end by a reflecting wall or by
/// dummy particles. [`Periodic`](super::Periodic),
/// [`ReflectingWall`](super::ReflectingWall) and
/// [`DummyParticles`](super::DummyParticles) are boxes of one kind;
/// [`and`](BoxBoundary::and) composes them.
///
/// ```
/// use contact_sph::boundary::{BoundaryHandler, BoxBoundary, DummyParticles, Periodic};
///
/// // A 2D tube along x: dummy particles at its ends, periodic across.
/// let b: BoxBoundary<2> = DummyParticles::on_axis(0, -0.5, 0.5).unwrap().and(Periodic::along(1, 0.0, 0.1).unwrap()).unwrap();
/// assert_eq!(b.name(), "dummy+periodic");
/// ```
///
/// # The ghosts
/// - **Periodic axis** $\[lo, hi)$, period $L$: a particle within reach of
///   one end has an image shifted by $\pm L$ beyond the other, with its full
///   state. After every step positions are wrapped back into $\[lo, hi)$.
/// - **Reflecting wall** at $x\_w(t)$ moving at $v\_w$ along the axis: the
///   image of a particle within reach sits at $2x\_w - x$ with velocity
///   component $2v\_w - v$ along the axis and the same mass, density,
///   pressure and smoothing length. The pair of a particle and its own image
///   is a Riemann problem whose contact velocity is $v\_w$ by symmetry: the
///   wall is impermeable, and a moving wall (a piston) pushes the gas.
/// - **Dummy particles** beyond a plane $x\_d$: at $t = 0$, the mirror images
///   of the fluid within $n \Delta$ of the plane ($\Delta = (m/\rho)^{1/D}$
///   the particle's spacing, $n$ rows, at least $\lceil 1.5\\, k h / \Delta\rceil$
///   so the support stays filled if $h$ grows by half), holding the state of
///   the particle they mirror as the run starts (its summed density, with
///   summation density). They never change after, but move at that
///   particle's velocity: the undisturbed gas beyond the end, as the paper's
///   dummy particles are (in 1D, rows continuing the end particle's spacing
///   and state).
///
/// Near an edge or corner, images compose: a particle near two faces has an
/// image across each and one across both. Images of particles and of dummy
/// particles are rebuilt before every neighbour search.
#[derive(Clone, Debug, PartialEq)]
pub struct BoxBoundary<const D: usize, T: Real = f64> {
    axes: [AxisRule<T>; D],
    rows: Option<usize>,
    support: T,
    dummies: Vec<Dummy<D, T>>,
    images: Vec<Image<D>>,
}

impl<const D: usize, T: Real> Default for BoxBoundary<D, T> {
    fn default() -> Self {
        Self::new()
    }
}

/// Checks an interval of a boundary.
fn interval<T: Real>(boundary: &'static str, axis: usize, lo: T, hi: T) -> Result<(), BoundaryError> {
    if lo.is_finite() && hi.is_finite() && lo < hi {
        Ok(())
    } else {
        Err(BoundaryError::InvalidInterval { boundary, axis, lo: to_f64(lo), hi: to_f64(hi) })
    }
}

impl<const D: usize, T: Real> BoxBoundary<D, T> {
    /// Every axis open: no ghosts.
    pub fn new() -> Self {
        Self { axes: [AxisRule::Open; D], rows: None, support: lit(3.0), dummies: Vec::new(), images: Vec::new() }
    }

    fn set(mut self, boundary: &'static str, axis: usize, rule: AxisRule<T>) -> Result<Self, BoundaryError> {
        let invalid = |reason| BoundaryError::InvalidAxis { boundary, axis, dim: D, reason };
        match self.axes.get(axis) {
            None => Err(invalid("no such axis")),
            Some(AxisRule::Open) => {
                self.axes[axis] = rule;
                Ok(self)
            }
            Some(_) => Err(invalid("axis already bounded")),
        }
    }

    /// Makes `axis` periodic on $\[lo, hi)$.
    pub fn periodic(self, axis: usize, lo: T, hi: T) -> Result<Self, BoundaryError> {
        interval("periodic", axis, lo, hi)?;
        self.set("periodic", axis, AxisRule::Periodic { lo, hi })
    }

    /// Closes `axis` by reflecting walls at either end or both (at least one).
    pub fn walls(self, axis: usize, lo: Option<Wall<T>>, hi: Option<Wall<T>>) -> Result<Self, BoundaryError> {
        if lo.is_none() && hi.is_none() {
            return Err(BoundaryError::NoWall { boundary: "wall", axis });
        }
        for (face, w) in [(Face::Lower, lo), (Face::Upper, hi)] {
            if let Some(w) = w
                && !(w.x0.is_finite() && w.velocity.is_finite())
            {
                let (position, velocity) = (to_f64(w.x0), to_f64(w.velocity));
                return Err(BoundaryError::InvalidWall { boundary: "wall", axis, face, position, velocity });
            }
        }
        if let (Some(l), Some(h)) = (lo, hi) {
            interval("wall", axis, l.x0, h.x0)?;
        }
        self.set("wall", axis, AxisRule::Ends { lo: lo.map(End::Mirror), hi: hi.map(End::Mirror) })
    }

    /// Closes `axis` by dummy particles beyond either plane or both.
    pub fn dummy(self, axis: usize, lo: Option<T>, hi: Option<T>) -> Result<Self, BoundaryError> {
        if lo.is_none() && hi.is_none() {
            return Err(BoundaryError::NoWall { boundary: "dummy", axis });
        }
        for x in lo.iter().chain(hi.iter()) {
            if !x.is_finite() {
                return Err(BoundaryError::InvalidInterval {
                    boundary: "dummy",
                    axis,
                    lo: to_f64(lo.unwrap_or(*x)),
                    hi: to_f64(hi.unwrap_or(*x)),
                });
            }
        }
        if let (Some(l), Some(h)) = (lo, hi) {
            interval("dummy", axis, l, h)?;
        }
        self.set("dummy", axis, AxisRule::Ends { lo: lo.map(End::Dummy), hi: hi.map(End::Dummy) })
    }

    /// Asks for exactly `rows` rows of dummy particles at each dummy face
    /// (in units of each particle's spacing); fewer than the kernel's
    /// support needs is an error at [`init`](BoundaryHandler::init).
    pub fn with_dummy_rows(mut self, rows: usize) -> Self {
        self.rows = Some(rows);
        self
    }

    /// This box with the axes of `other` added: each axis may be bounded by
    /// one of the two only.
    pub fn and(mut self, other: impl Into<BoxBoundary<D, T>>) -> Result<Self, BoundaryError> {
        let other = other.into();
        for (axis, rule) in other.axes.iter().enumerate() {
            if *rule != AxisRule::Open {
                let name = match rule {
                    AxisRule::Periodic { .. } => "periodic",
                    AxisRule::Ends { lo: Some(End::Dummy(_)), .. } | AxisRule::Ends { hi: Some(End::Dummy(_)), .. } => {
                        "dummy"
                    }
                    _ => "wall",
                };
                self = self.set(name, axis, *rule)?;
            }
        }
        self.rows = self.rows.or(other.rows);
        Ok(self)
    }

    /// The interval $\[lo, hi)$ of `axis`, if it is periodic.
    pub(crate) fn periodic_interval(&self, axis: usize) -> Option<(T, T)> {
        match self.axes.get(axis) {
            Some(AxisRule::Periodic { lo, hi }) => Some((*lo, *hi)),
            _ => None,
        }
    }

    /// The period of `axis`, if it is periodic.
    pub fn period(&self, axis: usize) -> Option<T> {
        match self.axes.get(axis) {
            Some(AxisRule::Periodic { lo, hi }) => Some(*hi - *lo),
            _ => None,
        }
    }

    /// `"periodic"`, `"wall"`, `"dummy"`, a combination such as
    /// `"dummy+periodic"`, or `"none"` when every axis is open.
    pub fn name(&self) -> &'static str {
        let (mut periodic, mut wall, mut dummy) = (false, false, false);
        for rule in &self.axes {
            match rule {
                AxisRule::Open => {}
                AxisRule::Periodic { .. } => periodic = true,
                AxisRule::Ends { lo, hi } => {
                    for end in lo.iter().chain(hi.iter()) {
                        match end {
                            End::Mirror(_) => wall = true,
                            End::Dummy(_) => dummy = true,
                        }
                    }
                }
            }
        }
        match (dummy, wall, periodic) {
            (false, false, false) => "none",
            (false, false, true) => "periodic",
            (false, true, false) => "wall",
            (true, false, false) => "dummy",
            (true, false, true) => "dummy+periodic",
            (false, true, true) => "wall+periodic",
            (true, true, false) => "dummy+wall",
            (true, true, true) => "dummy+wall+periodic",
        }
    }

    /// The fluid must lie inside every bounded interval at $t = 0$, and a
    /// periodic interval must be longer than twice the kernel's reach.
    fn check_initial(&self, sys: &ParticleSystem<D, T>) -> Result<(), BoundaryError> {
        let h_max = max_h(sys);
        for (axis, rule) in self.axes.iter().enumerate() {
            let (lo, hi) = match rule {
                AxisRule::Open => continue,
                AxisRule::Periodic { lo, hi } => {
                    let reach = self.support * h_max;
                    if !(lit::<T>(2.0) * reach < *hi - *lo) {
                        let (period, reach) = (to_f64(*hi - *lo), to_f64(reach));
                        return Err(BoundaryError::PeriodTooShort { axis, period, reach });
                    }
                    (*lo, *hi)
                }
                AxisRule::Ends { lo, hi } => {
                    let far = T::max_value().unwrap_or(lit(f64::MAX));
                    (lo.map(|e| e.position(0.0)).unwrap_or(-far), hi.map(|e| e.position(0.0)).unwrap_or(far))
                }
            };
            // On a wall or dummy plane a particle would coincide with its own
            // mirror image: the ends are excluded there, kept on a periodic axis.
            let closed = matches!(rule, AxisRule::Ends { .. });
            let inside = |x: T| if closed { x > lo && x < hi } else { x >= lo && x <= hi };
            if let Some((particle, x)) = sys.positions().iter().enumerate().find(|(_, x)| !inside(x[axis])) {
                return Err(BoundaryError::Outside {
                    boundary: self.name(),
                    particle,
                    axis,
                    position: to_f64(x[axis]),
                    lo: to_f64(lo),
                    hi: to_f64(hi),
                });
            }
        }
        Ok(())
    }

    /// The dummy particles of the initial state: mirror images of the fluid
    /// near each dummy plane (composed where planes meet), frozen.
    fn place_dummies(&mut self, sys: &ParticleSystem<D, T>) -> Result<(), BoundaryError> {
        self.dummies.clear();
        let support = self.support;
        let three_halves = lit::<T>(1.5);
        for i in 0..sys.len() {
            let g = sys.particle(i);
            let spacing = root_d::<T, D>(g.m / g.rho);
            let needed = to_f64(three_halves * support * g.h / spacing).ceil().max(1.0) as usize;
            let mut options = [[None; 3]; D];
            let mut any = false;
            for (axis, rule) in self.axes.iter().enumerate() {
                let AxisRule::Ends { lo, hi } = rule else { continue };
                for (k, (end, face)) in [(lo, Face::Lower), (hi, Face::Upper)].into_iter().enumerate() {
                    let Some(End::Dummy(plane)) = end else { continue };
                    let rows = match self.rows {
                        Some(r) if r < needed => {
                            return Err(BoundaryError::TooFewRows { axis, face, rows: r, needed });
                        }
                        Some(r) => r,
                        None => needed,
                    };
                    let depth = spacing * lit::<T>(rows as f64);
                    if (g.x[axis] - *plane).abs() < depth {
                        options[axis][k] = Some((*plane, 5 + k as u64));
                        any = true;
                    }
                }
            }
            if !any {
                continue;
            }
            let source_key = FIXED_KEYS | particle_key(sys.id[i]);
            for_each_combination(&options, |planes| {
                let mut x = g.x;
                let mut key = source_key;
                for (axis, plane) in planes.iter().enumerate() {
                    if let Some((p, code)) = plane {
                        x[axis] = lit::<T>(2.0) * *p - x[axis];
                        key |= code << (3 * axis);
                    }
                }
                self.dummies.push(Dummy { source: i as u32, key, x0: x, state: GhostParticle { x, ..g } });
            });
        }
        Ok(())
    }

    /// The largest $h$ of the fluid within the kernel's largest reach of each
    /// face: `[axis][0]` the lower face, `[axis][1]` the upper.
    fn face_h(&self, sys: &ParticleSystem<D, T>, time: f64) -> [[T; 2]; D] {
        self.face_h_within(sys, time, max_h(sys))
    }

    /// [`face_h`](Self::face_h) with the strip set by `h_max` (in a
    /// distributed run the largest $h$ of all ranks, so that the maximum
    /// over the ranks is the one-process value).
    pub(crate) fn face_h_within(&self, sys: &ParticleSystem<D, T>, time: f64, h_max: T) -> [[T; 2]; D] {
        let strip = self.support * h_max;
        let mut out = [[T::zero(); 2]; D];
        for (axis, rule) in self.axes.iter().enumerate() {
            let Some([lo, hi]) = self.imaging_planes(rule, time) else { continue };
            for (x, &h) in sys.positions().iter().zip(sys.smoothing_lengths()) {
                if lo.is_some_and(|p| x[axis] - p < strip) && h > out[axis][0] {
                    out[axis][0] = h;
                }
                if hi.is_some_and(|p| p - x[axis] < strip) && h > out[axis][1] {
                    out[axis][1] = h;
                }
            }
        }
        out
    }

    /// Whether any axis makes images (periodic ends or walls).
    pub(crate) fn has_imaging_planes(&self) -> bool {
        self.axes.iter().any(|rule| self.imaging_planes(rule, 0.0).is_some_and(|p| p.iter().any(Option::is_some)))
    }

    /// The planes across which an axis makes images as a run goes (periodic
    /// ends and walls; dummy planes image only at $t = 0$).
    fn imaging_planes(&self, rule: &AxisRule<T>, time: f64) -> Option<[Option<T>; 2]> {
        match rule {
            AxisRule::Open => None,
            AxisRule::Periodic { lo, hi } => Some([Some(*lo), Some(*hi)]),
            AxisRule::Ends { lo, hi } => {
                let wall = |e: &Option<End<T>>| match e {
                    Some(End::Mirror(w)) => Some(w.position(time)),
                    _ => None,
                };
                Some([wall(lo), wall(hi)])
            }
        }
    }

    /// Every fluid particle must stay on the inner side of every wall.
    pub(crate) fn check_walls(&self, sys: &ParticleSystem<D, T>, time: f64) -> Result<(), BoundaryError> {
        for (axis, rule) in self.axes.iter().enumerate() {
            let AxisRule::Ends { lo, hi } = rule else { continue };
            for (end, face) in [(lo, Face::Lower), (hi, Face::Upper)] {
                let Some(End::Mirror(w)) = end else { continue };
                let xw = w.position(time);
                let beyond = |x: T| if face == Face::Lower { x < xw } else { x > xw };
                if let Some((particle, x)) = sys.positions().iter().enumerate().find(|(_, x)| beyond(x[axis])) {
                    return Err(BoundaryError::Crossed {
                        boundary: "wall",
                        particle,
                        axis,
                        face,
                        position: to_f64(x[axis]),
                        wall: to_f64(xw),
                    });
                }
            }
        }
        Ok(())
    }

    /// The images of one source at `x` with smoothing length `h`: on each
    /// axis, the operations whose plane is within reach.
    pub(crate) fn options(
        &self,
        x: &SVector<T, D>,
        h: T,
        face_h: &[[T; 2]; D],
        time: f64,
    ) -> Option<[[Option<Op>; 3]; D]> {
        let half = lit::<T>(0.5);
        let mut options = [[None; 3]; D];
        let mut any = false;
        for (axis, rule) in self.axes.iter().enumerate() {
            let Some([lo, hi]) = self.imaging_planes(rule, time) else { continue };
            let periodic = matches!(rule, AxisRule::Periodic { .. });
            let reach = |k: usize| self.support * half * (h + face_h[axis][k]);
            if let Some(p) = lo
                && x[axis] - p < reach(0)
            {
                options[axis][0] = Some(if periodic { Op::Up } else { Op::MirrorLo });
                any = true;
            }
            if let Some(p) = hi
                && p - x[axis] < reach(1)
            {
                options[axis][1] = Some(if periodic { Op::Down } else { Op::MirrorHi });
                any = true;
            }
        }
        any.then_some(options)
    }

    /// A source's state as its image: shifted or mirrored on each axis.
    pub(crate) fn transform(&self, mut g: GhostParticle<D, T>, ops: &[Op; D], time: f64) -> (GhostParticle<D, T>, u8) {
        let two = lit::<T>(2.0);
        let mut mirrored = 0u8;
        for (axis, op) in ops.iter().enumerate() {
            match (op, &self.axes[axis]) {
                (Op::Keep, _) => {}
                (Op::Up, AxisRule::Periodic { lo, hi }) => g.x[axis] += *hi - *lo,
                (Op::Down, AxisRule::Periodic { lo, hi }) => g.x[axis] -= *hi - *lo,
                (Op::MirrorLo, AxisRule::Ends { lo: Some(End::Mirror(w)), .. })
                | (Op::MirrorHi, AxisRule::Ends { hi: Some(End::Mirror(w)), .. }) => {
                    g.x[axis] = two * w.position(time) - g.x[axis];
                    g.v[axis] = two * w.velocity - g.v[axis];
                    mirrored |= 1 << axis;
                }
                _ => unreachable!("an image's operations come from its axis's rule"),
            }
        }
        (g, mirrored)
    }

    /// Checks the fluid against the box at $t = 0$ and places the dummy
    /// particles of the fluid in `sys` (in a distributed run, of the
    /// rank's own fluid). `support`: the kernel's, in units of $h$.
    pub(crate) fn prepare(&mut self, sys: &ParticleSystem<D, T>, support: T) -> Result<(), BoundaryError> {
        self.support = support;
        self.check_initial(sys)?;
        self.place_dummies(sys)
    }

    /// At $t = 0$, the dummies take their sources' states as the integrator
    /// starts from them (see [`BoundaryHandler::update_states`]).
    pub(crate) fn refresh_dummies(&mut self, sys: &ParticleSystem<D, T>, time: f64) {
        if time == 0.0 {
            for d in &mut self.dummies {
                let g = sys.particle(d.source as usize);
                d.state = GhostParticle { x: d.x0, ..g };
            }
        }
    }

    /// The dummy particles placed by [`prepare`](Self::prepare).
    pub(crate) fn dummies(&self) -> &[Dummy<D, T>] {
        &self.dummies
    }

    /// The origin of the ghost `image` makes: an image of a fluid
    /// particle, or a dummy (or its image) with its order key.
    pub(crate) fn origin(&self, image: &Image<D>) -> GhostOrigin {
        if image.of_dummy {
            GhostOrigin::Fixed { key: self.dummies[image.source as usize].key(&image.ops) }
        } else {
            GhostOrigin::Image { source: image.source, mirrored: mirrored(&image.ops) }
        }
    }

    /// A dummy particle's position at time `t`, wrapped on periodic axes.
    pub(crate) fn dummy_position(&self, d: &Dummy<D, T>, time: f64) -> SVector<T, D> {
        let mut x = d.x0 + d.state.v * lit::<T>(time);
        for (axis, rule) in self.axes.iter().enumerate() {
            if let AxisRule::Periodic { lo, hi } = rule {
                x[axis] = wrap(x[axis], *lo, *hi);
            }
        }
        x
    }

    /// Ghost `k`'s state: a dummy's, or an image's from its source.
    pub(crate) fn ghost_state(
        &self,
        sys: &ParticleSystem<D, T>,
        image: &Image<D>,
        time: f64,
    ) -> (GhostParticle<D, T>, u8) {
        let source = if image.of_dummy {
            let d = &self.dummies[image.source as usize];
            GhostParticle { x: self.dummy_position(d, time), ..d.state }
        } else {
            sys.particle(image.source as usize)
        };
        self.transform(source, &image.ops, time)
    }
}

/// `x` wrapped into $\[lo, hi)$ (left alone if not finite).
pub(crate) fn wrap<T: Real>(mut x: T, lo: T, hi: T) -> T {
    let period = hi - lo;
    while x < lo {
        x += period;
    }
    while x >= hi {
        x -= period;
    }
    x
}

/// The largest smoothing length of the fluid.
fn max_h<const D: usize, T: Real>(sys: &ParticleSystem<D, T>) -> T {
    sys.smoothing_lengths().iter().fold(T::zero(), |a, &h| if h > a { h } else { a })
}

/// Calls `f` with every combination of one choice per axis, `None` (keep)
/// or one of the axis's options, except the all-`None` one.
pub(crate) fn for_each_combination<const D: usize, X: Copy>(
    options: &[[Option<X>; 3]; D],
    mut f: impl FnMut(&[Option<X>; D]),
) {
    // Per axis: `None`, then the options present.
    let mut counts = [1usize; D];
    for (axis, o) in options.iter().enumerate() {
        counts[axis] += o.iter().filter(|x| x.is_some()).count();
    }
    let mut digit = [0usize; D];
    loop {
        let mut pick = [None; D];
        let mut identity = true;
        for axis in 0..D {
            if digit[axis] > 0 {
                pick[axis] = options[axis].iter().flatten().nth(digit[axis] - 1).copied();
                identity = false;
            }
        }
        if !identity {
            f(&pick);
        }
        let mut axis = 0;
        loop {
            if axis == D {
                return;
            }
            digit[axis] += 1;
            if digit[axis] < counts[axis] {
                break;
            }
            digit[axis] = 0;
            axis += 1;
        }
    }
}

impl<const D: usize, T: Real> BoundaryHandler<D, T> for BoxBoundary<D, T> {
    fn name(&self) -> &'static str {
        BoxBoundary::name(self)
    }

    fn init(&mut self, sys: &mut ParticleSystem<D, T>, support: T) -> Result<(), BoundaryError> {
        self.prepare(sys, support)?;
        self.update_positions(sys, 0.0)
    }

    fn update_positions(&mut self, sys: &mut ParticleSystem<D, T>, time: f64) -> Result<(), BoundaryError> {
        self.check_walls(sys, time)?;
        let face_h = self.face_h(sys, time);
        self.images.clear();
        let mut images = std::mem::take(&mut self.images);
        let mut add = |source: usize, of_dummy: bool, options: &[[Option<Op>; 3]; D]| {
            for_each_combination(options, |pick| {
                let ops = pick.map(|o| o.unwrap_or(Op::Keep));
                images.push(Image { source: source as u32, of_dummy, ops });
            });
        };
        for i in 0..sys.len() {
            if let Some(o) = self.options(&sys.x[i], sys.h[i], &face_h, time) {
                add(i, false, &o);
            }
        }
        for (k, d) in self.dummies.iter().enumerate() {
            if let Some(o) = self.options(&self.dummy_position(d, time), d.state.h, &face_h, time) {
                add(k, true, &o);
            }
        }
        self.images = images;
        let mut ghosts = sys.ghosts_mut();
        ghosts.clear();
        for d in &self.dummies {
            let key = d.key(&[Op::Keep; D]);
            ghosts.push(GhostParticle { x: self.dummy_position(d, time), ..d.state }, GhostOrigin::Fixed { key });
        }
        for image in &self.images {
            let (g, _) = self.ghost_state(ghosts.system(), image, time);
            ghosts.push(g, self.origin(image));
        }
        Ok(())
    }

    /// Refreshes every image from its source. At $t = 0$ the dummy particles
    /// take their source's state as the integrator starts from it (with
    /// summation density, the summed density and the internal energy that
    /// keeps the given pressure, and the smoothing length the system's rule
    /// gives for it): so they continue the fluid exactly. Afterwards they
    /// never change.
    fn update_states(&mut self, sys: &mut ParticleSystem<D, T>, time: f64) -> Result<(), BoundaryError> {
        self.refresh_dummies(sys, time);
        let n_dummies = self.dummies.len();
        let mut ghosts = sys.ghosts_mut();
        if time == 0.0 {
            for (k, d) in self.dummies.iter().enumerate() {
                ghosts.set(k, GhostParticle { x: self.dummy_position(d, time), ..d.state });
            }
        }
        for (k, image) in self.images.iter().enumerate() {
            let (g, _) = self.ghost_state(ghosts.system(), image, time);
            ghosts.set(n_dummies + k, g);
        }
        Ok(())
    }

    fn end_step(&mut self, sys: &mut ParticleSystem<D, T>) {
        for (axis, rule) in self.axes.iter().enumerate() {
            if let AxisRule::Periodic { lo, hi } = rule {
                for x in sys.fluid_positions_mut() {
                    x[axis] = wrap(x[axis], *lo, *hi);
                }
            }
        }
    }
}
