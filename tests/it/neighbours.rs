//! Neighbour search: the fast search (1D sorted sweep, 2D/3D tree) against
//! an all-pairs reference.
//!
//! - property tests in 1D, 2D and 3D on random particle sets with differing
//!   $h$: spread out, clustered (dense clumps far apart, and one far-away
//!   particle that forces the cell grid to widen), with ghost particles, in
//!   random (unsorted) order; the pair set is exactly the reference's and
//!   `brute_force_pairs`'s, each unordered pair once as $(i, j)$ with $i$ fluid
//!   and $i$ a fluid particle, never two ghosts;
//! - the same after moving the particles and updating the same `Neighbours`
//!   again (the 1D insertion sort, and its fall-back to a full sort);
//! - `Pair::w` and `Pair::dw` are the kernel at $(r_{ij}, (h_i + h_j)/2)$;
//! - coincident particles give `ConfigError::CoincidentParticles`;
//! - in 2D and 3D the candidates tested per pair found stay within
//!   four times the uniform lattices' where $h$ spans a factor 10 (a fine block inside
//!   a coarse lattice), instead of growing as $10^D$.

use contact_sph::error::Coincident;
use contact_sph::particles::reference::brute_force_pairs;
use contact_sph::particles::{GhostOrigin, GhostParticle, Neighbours, Pair};
use contact_sph::scene::lattice::{Lattice, LatticeKind};
use contact_sph::{CubicSpline, Execution, IdealGas, Kernel, ParticleSystem, Quintic};
use nalgebra::SVector;
use proptest::prelude::*;

/// A fluid system at positions `x` with smoothing lengths `h`, and ghosts
/// `(position, h)` after it. Every other field is a constant valid state.
fn system<const D: usize>(x: &[SVector<f64, D>], h: &[f64], ghosts: &[(SVector<f64, D>, f64)]) -> ParticleSystem<D> {
    let n = x.len();
    let gas = IdealGas::new(1.4).expect("gamma 1.4 is valid");
    let mut sys = ParticleSystem::<D>::builder(gas)
        .positions(x.to_vec())
        .velocities(vec![SVector::zeros(); n])
        .masses(vec![1.0; n])
        .densities(vec![1.0; n])
        .pressures(vec![1.0; n])
        .smoothing_lengths(h.to_vec())
        .build()
        .expect("a valid system");
    let mut g = sys.ghosts_mut();
    for (k, &(x, h)) in ghosts.iter().enumerate() {
        let origin = GhostOrigin::Fixed { key: u64::MAX - k as u64 };
        g.push(GhostParticle { x, v: SVector::zeros(), m: 1.0, rho: 1.0, e: 2.5, p: 1.0, h }, origin);
    }
    sys
}

/// The reference written here, independently of the crate: all $(i, j)$,
/// $i < j$, $i$ fluid, with $|x_i - x_j| < k (h_i + h_j)/2$ (compared as
/// squares, as the search does, so that no rounding tie can differ).
fn reference<const D: usize>(sys: &ParticleSystem<D>, support: f64) -> Vec<(usize, usize)> {
    let all = sys.all();
    let mut out = Vec::new();
    for i in 0..sys.len() {
        for j in i + 1..all.x.len() {
            let reach = support * 0.5 * (all.h[i] + all.h[j]);
            if (all.x[j] - all.x[i]).norm_squared() < reach * reach {
                out.push((i, j));
            }
        }
    }
    out
}

/// The first coincident pair $(i, j)$, $i < j$, $i$ fluid, if any.
fn coincident<const D: usize>(sys: &ParticleSystem<D>) -> Option<(usize, usize)> {
    let x = sys.all().x;
    (0..sys.len()).flat_map(|i| (i + 1..x.len()).map(move |j| (i, j))).find(|&(i, j)| x[i] == x[j])
}

fn fail(msg: String) -> TestCaseError {
    TestCaseError::fail(msg)
}

/// Updates `nbrs` on `sys` and checks everything the search promises.
fn check<const D: usize, K: Kernel<D>>(
    sys: &ParticleSystem<D>,
    kernel: &K,
    nbrs: &mut Neighbours,
) -> Result<(), TestCaseError> {
    let support = kernel.support();
    let result = nbrs.update(sys, kernel, Execution::Serial);
    let n_all = sys.all().x.len();
    let any_coincident = (0..sys.len()).any(|i| (i + 1..n_all).any(|j| sys.all().x[i] == sys.all().x[j]));
    match result {
        Err(Coincident { i, j }) => {
            let x = sys.all().x;
            prop_assert!(
                i != j && i.min(j) < sys.len() && i.max(j) < n_all && x[i] == x[j],
                "reported ({i}, {j}) do not coincide"
            );
            return Ok(());
        }
        Ok(()) => prop_assert!(!any_coincident, "coincident particles {:?} not reported", coincident(sys)),
    }
    let pairs: Vec<Pair> = nbrs.pairs().collect();
    prop_assert_eq!(nbrs.pair_count(), pairs.len());
    // Grouped by i, in increasing i; i fluid, j any other particle (in 1D i is
    // the one further left unless that is a ghost, so i > j happens).
    for w in pairs.windows(2) {
        prop_assert!(w[0].i <= w[1].i, "pairs not grouped by i: {:?} before {:?}", w[0], w[1]);
    }
    for p in &pairs {
        prop_assert!(p.i != p.j && p.i < sys.len() && p.j < n_all, "bad pair {:?}", p);
    }
    // Compared as unordered pairs, written (smaller, larger index).
    let mut found: Vec<(usize, usize)> = pairs.iter().map(|p| (p.i.min(p.j), p.i.max(p.j))).collect();
    found.sort_unstable();
    let distinct = found.windows(2).all(|w| w[0] != w[1]);
    prop_assert!(distinct, "a pair is listed twice");
    let expected = reference(sys, support);
    if found != expected {
        let missing: Vec<_> = expected.iter().filter(|p| found.binary_search(p).is_err()).collect();
        let extra: Vec<_> = found.iter().filter(|p| expected.binary_search(p).is_err()).collect();
        return Err(fail(format!("missing {missing:?}, extra {extra:?}")));
    }
    let mut brute = brute_force_pairs(sys, support);
    brute.sort_unstable();
    prop_assert_eq!(&brute, &expected, "brute_force_pairs differs from the reference");
    // Kernel values at (r, h_ij). `w` and the fused form the search may use
    // differ by one rounding of q = r/h: 64 ulps of W(0) (see the kernel tests).
    let all = sys.all();
    for p in &pairs {
        let r = (all.x[p.i] - all.x[p.j]).norm();
        let h = 0.5 * (all.h[p.i] + all.h[p.j]);
        let tol = 64.0 * f64::EPSILON * kernel.w(0.0, h);
        let (w, dw) = (kernel.w(r, h), kernel.dw_dr(r, h));
        prop_assert!((p.w - w).abs() <= tol, "pair {:?}: W = {}, kernel {}", p, p.w, w);
        prop_assert!((p.dw - dw).abs() <= tol / h, "pair {:?}: dW/dr = {}, kernel {}", p, p.dw, dw);
    }
    // Threads change nothing (with the rayon feature; else the same loop).
    let mut par = Neighbours::new();
    par.update(sys, kernel, Execution::Parallel).map_err(|e| fail(format!("parallel: {e}")))?;
    prop_assert!(par.pairs().eq(pairs.iter().copied()), "the parallel search lists other pairs");
    Ok(())
}

/// How the particles of a generated set are laid out.
#[derive(Clone, Debug)]
enum Layout {
    /// Uniform in the unit box.
    Spread,
    /// Around a few centres, each particle within `spread` of its centre.
    Clustered { centres: Vec<[f64; 3]>, spread: f64 },
    /// Spread, plus one fluid particle `distance` away on the diagonal:
    /// the cell grid must widen to keep its cell count bounded.
    Outlier { distance: f64 },
}

/// A generated particle set in the unit cube (the first D coordinates are used).
#[derive(Clone, Debug)]
struct Scene {
    /// Fluid: unit-cube coordinates and smoothing length.
    fluid: Vec<([f64; 3], f64)>,
    /// Ghosts: coordinates in [-0.2, 1.2] and smoothing length.
    ghosts: Vec<([f64; 3], f64)>,
    layout: Layout,
    /// Use the cubic spline (support 2) instead of the quintic (support 3).
    cubic: bool,
    /// Give every particle the first one's h: then many pairs lie just
    /// inside the largest reach, which is the cell width of the grid.
    equal_h: bool,
}

/// Smoothing lengths from 0.002 to 0.2 (log-uniform), so that particles see
/// from none to all of the others, and pairs mix very different h.
fn any_h() -> impl Strategy<Value = f64> {
    (-2.7f64..-0.7).prop_map(|e| 10f64.powf(e))
}

fn layout() -> impl Strategy<Value = Layout> {
    prop_oneof![
        Just(Layout::Spread),
        (prop::collection::vec(prop::array::uniform3(0.0f64..1.0), 1..4), -6.0f64..-1.0)
            .prop_map(|(centres, e)| Layout::Clustered { centres, spread: 10f64.powf(e) }),
        (1.0f64..6.0).prop_map(|e| Layout::Outlier { distance: 10f64.powf(e) }),
    ]
}

fn scene(max_fluid: usize, max_ghosts: usize) -> impl Strategy<Value = Scene> {
    (
        prop::collection::vec((prop::array::uniform3(0.0f64..1.0), any_h()), 1..max_fluid),
        prop::collection::vec((prop::array::uniform3(-0.2f64..1.2), any_h()), 0..max_ghosts),
        layout(),
        any::<bool>(),
        any::<bool>(),
    )
        .prop_map(|(fluid, ghosts, layout, cubic, equal_h)| Scene { fluid, ghosts, layout, cubic, equal_h })
}

impl Scene {
    /// Positions and smoothing lengths of fluid and ghosts in `D` dimensions.
    #[allow(clippy::type_complexity)]
    fn build<const D: usize>(&self) -> (Vec<SVector<f64, D>>, Vec<f64>, Vec<(SVector<f64, D>, f64)>) {
        let vec = |c: &[f64; 3]| SVector::<f64, D>::from_fn(|k, _| c[k]);
        let mut x: Vec<SVector<f64, D>> = match &self.layout {
            Layout::Spread | Layout::Outlier { .. } => self.fluid.iter().map(|(c, _)| vec(c)).collect(),
            Layout::Clustered { centres, spread } => self
                .fluid
                .iter()
                .enumerate()
                .map(|(k, (c, _))| {
                    let centre = vec(&centres[k % centres.len()]);
                    centre + (vec(c) * 2.0 - SVector::repeat(1.0)) * *spread
                })
                .collect(),
        };
        if let Layout::Outlier { distance } = self.layout {
            x[0] = SVector::repeat(distance);
        }
        let h_of = |h: f64| if self.equal_h { self.fluid[0].1 } else { h };
        let h = self.fluid.iter().map(|&(_, h)| h_of(h)).collect();
        let ghosts = self.ghosts.iter().map(|(c, h)| (vec(c), h_of(*h))).collect();
        (x, h, ghosts)
    }

    fn check<const D: usize>(&self) -> Result<(), TestCaseError> {
        let (x, h, ghosts) = self.build::<D>();
        let mut sys = system::<D>(&x, &h, &ghosts);
        let mut nbrs = Neighbours::new();
        let run = |sys: &ParticleSystem<D>, nbrs: &mut Neighbours| {
            if self.cubic { check::<D, _>(sys, &CubicSpline, nbrs) } else { check::<D, _>(sys, &Quintic, nbrs) }
        };
        run(&sys, &mut nbrs)?;
        // Move the fluid a little (nearly sorted: the 1D insertion sort) and
        // update the same structure.
        let jitter = 0.01;
        for (k, x) in sys.fluid_positions_mut().iter_mut().enumerate() {
            x[0] += jitter * ((k as f64 * 0.618).fract() - 0.5);
        }
        run(&sys, &mut nbrs)?;
        // Reverse the fluid's order along x (far from sorted: the fall-back
        // to a full sort), same particle count, same structure.
        for x in sys.fluid_positions_mut().iter_mut() {
            x[0] = 1.0 - x[0];
        }
        run(&sys, &mut nbrs)?;
        // Fewer ghosts: the particle count changes.
        let mut sys = system::<D>(&x, &h, &ghosts[..ghosts.len() / 2]);
        sys.fluid_positions_mut().iter_mut().for_each(|x| x[0] = -x[0]);
        run(&sys, &mut nbrs)
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(1024))]

    #[test]
    fn matches_brute_force_1d(scene in scene(150, 16)) {
        scene.check::<1>()?;
    }

    #[test]
    fn matches_brute_force_2d(scene in scene(150, 16)) {
        scene.check::<2>()?;
    }

    #[test]
    fn matches_brute_force_3d(scene in scene(150, 16)) {
        scene.check::<3>()?;
    }

    /// Random 1D lines with many particles per h, in a shuffled order.
    #[test]
    fn dense_unsorted_line(
        xs in prop::collection::vec(0.0f64..1.0, 2..300),
        h in prop::collection::vec(0.005f64..0.05, 300),
        swaps in prop::collection::vec((0usize..300, 0usize..300), 0..300),
    ) {
        let mut x: Vec<SVector<f64, 1>> = xs.iter().map(|&v| SVector::<f64, 1>::new(v)).collect();
        let n = x.len();
        for &(a, b) in &swaps {
            x.swap(a % n, b % n);
        }
        let sys = system::<1>(&x, &h[..n], &[]);
        check::<1, _>(&sys, &Quintic, &mut Neighbours::new())?;
    }
}

/// More than one chunk of fluid particles (the pairs are stored per 1024),
/// in every dimension, with ghosts all around.
#[test]
fn several_chunks() {
    fn run<const D: usize>(n: usize) {
        let mut seed = 0x2545_f491_4f6c_dd1d_u64;
        let mut next = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let side = (n as f64).powf(1.0 / D as f64);
        let x: Vec<SVector<f64, D>> = (0..n).map(|_| SVector::from_fn(|_, _| next() * side)).collect();
        let h: Vec<f64> = (0..n).map(|_| 0.3 + 0.4 * next()).collect();
        let ghosts: Vec<_> = (0..200).map(|_| (SVector::from_fn(|_, _| (next() * 1.4 - 0.2) * side), 0.5)).collect();
        let sys = system::<D>(&x, &h, &ghosts);
        let mut nbrs = Neighbours::new();
        if let Err(e) = check::<D, _>(&sys, &Quintic, &mut nbrs) {
            panic!("{D}D, {n} particles: {e}");
        }
        assert!(nbrs.pair_count() > n, "{D}D: too few pairs ({}) for a meaningful test", nbrs.pair_count());
    }
    run::<1>(3000);
    run::<2>(3000);
    run::<3>(2500);
}

/// Two ghosts within reach of each other are never a pair; a fluid particle
/// and a ghost are.
#[test]
fn ghost_pairs() {
    let x = [SVector::<f64, 2>::new(0.0, 0.0)];
    let ghosts = [
        (SVector::<f64, 2>::new(0.1, 0.0), 0.1),
        (SVector::<f64, 2>::new(0.15, 0.0), 0.1),
        (SVector::<f64, 2>::new(5.0, 0.0), 0.1),
    ];
    let sys = system::<2>(&x, &[0.1], &ghosts);
    let mut nbrs = Neighbours::new();
    nbrs.update(&sys, &Quintic, Execution::Serial).expect("no coincident particles");
    let pairs: Vec<(usize, usize)> = nbrs.pairs().map(|p| (p.i, p.j)).collect();
    assert_eq!(pairs, vec![(0, 1), (0, 2)]);
}

/// The boundary of the support is exclusive: $r = k h_{ij}$ is no pair, a
/// hair less is.
#[test]
fn support_is_exclusive() {
    // h = 0.5 and 0.25: h_ij = 0.375, reach 3 * 0.375 = 1.125, all exact in binary.
    let at = |r: f64| {
        let x = [SVector::<f64, 1>::new(0.0), SVector::<f64, 1>::new(r)];
        let sys = system::<1>(&x, &[0.5, 0.25], &[]);
        let mut nbrs = Neighbours::new();
        nbrs.update(&sys, &Quintic, Execution::Serial).expect("no coincident particles");
        nbrs.pair_count()
    };
    assert_eq!(at(1.125), 0);
    assert_eq!(at(1.125 - 1e-12), 1);
    assert_eq!(at(-1.125), 0);
    assert_eq!(at(-(1.125 - 1e-12)), 1);
}

#[test]
fn coincident_particles_are_an_error() {
    fn expect<const D: usize>(x: &[SVector<f64, D>], ghosts: &[(SVector<f64, D>, f64)], pair: (usize, usize)) {
        let h = vec![0.1; x.len()];
        let sys = system::<D>(x, &h, ghosts);
        let err = Neighbours::new().update(&sys, &Quintic, Execution::Serial);
        assert_eq!(err, Err(Coincident { i: pair.0, j: pair.1 }), "{D}D");
    }
    let p1 = |a: f64| SVector::<f64, 1>::new(a);
    let p2 = |a: f64, b: f64| SVector::<f64, 2>::new(a, b);
    let p3 = |a: f64, b: f64, c: f64| SVector::<f64, 3>::new(a, b, c);
    // Fluid with fluid, in input order that is not sorted.
    expect::<1>(&[p1(0.3), p1(0.1), p1(0.2), p1(0.1)], &[], (1, 3));
    expect::<2>(&[p2(0.3, 0.1), p2(0.1, 0.1), p2(0.3, 0.1)], &[], (0, 2));
    expect::<3>(&[p3(0.0, 0.0, 0.0), p3(0.1, 0.0, 0.0), p3(0.1, 0.0, 0.0)], &[], (1, 2));
    // Fluid with a ghost.
    expect::<1>(&[p1(0.0), p1(0.1)], &[(p1(0.1), 0.1)], (1, 2));
    expect::<2>(&[p2(0.0, 0.0)], &[(p2(0.2, 0.0), 0.1), (p2(0.0, 0.0), 0.1)], (0, 2));
    expect::<3>(&[p3(0.0, 0.0, 0.0)], &[(p3(0.0, 0.0, 0.0), 0.1)], (0, 1));
}

/// Kernel values of the pairs on a regular lattice, where they are known in
/// closed form: 1D, dx = 1, h = 1.2, quintic, $W(k, 1.2)$ for $k = 1, 2, 3$.
#[test]
fn lattice_pair_values() {
    let x: Vec<SVector<f64, 1>> = (0..20).map(|k| SVector::<f64, 1>::new(k as f64)).collect();
    let sys = system::<1>(&x, &[1.2; 20], &[]);
    let mut nbrs = Neighbours::new();
    nbrs.update(&sys, &Quintic, Execution::Serial).expect("a lattice");
    // Reach 3.6: partners up to 3 places away.
    let expected: usize = (0..20).map(|i: usize| (19 - i).min(3)).sum();
    assert_eq!(nbrs.pair_count(), expected);
    let w = |q: f64| {
        let p = |t: f64| if t > 0.0 { f64::powi(t, 5) } else { 0.0 };
        (p(3.0 - q) - 6.0 * p(2.0 - q) + 15.0 * p(1.0 - q)) / 120.0 / 1.2
    };
    for p in nbrs.pairs() {
        let q = (p.j - p.i) as f64 / 1.2;
        // The closed form against the crate's kernel: rounding only.
        assert!((p.w - w(q)).abs() < 1e-15, "pair {p:?}: W = {}, closed form {}", p.w, w(q));
    }
}

/// The particles of `x` in Morton (Z) order, as the integrator keeps them:
/// the tree's leaves are runs of consecutive particles.
fn morton_sorted<const D: usize>(mut x: Vec<(SVector<f64, D>, f64)>, lo: f64, hi: f64) -> Vec<(SVector<f64, D>, f64)> {
    let key = |p: &SVector<f64, D>| {
        let mut k = 0u64;
        for b in (0..20).rev() {
            for d in 0..D {
                let q = ((p[d] - lo) / (hi - lo) * (1 << 20) as f64) as u64;
                k = (k << 1) | ((q >> b) & 1);
            }
        }
        k
    };
    x.sort_by_key(|(p, _)| key(p));
    x
}

/// The crate's square (2D) or simple cubic (3D) lattice of spacing `dx` over
/// `[lo, hi]^D`, without the points in `[a, b)^D` when a hole is given, each
/// point with $h = \eta\, dx$.
fn lattice<const D: usize>(
    lo: f64,
    hi: f64,
    dx: f64,
    eta: f64,
    hole: Option<(f64, f64)>,
) -> Vec<(SVector<f64, D>, f64)> {
    let kind = if D == 2 { LatticeKind::Square } else { LatticeKind::Cubic };
    let corner = |c: f64| SVector::<f64, D>::from_element(c);
    let points = Lattice::new(kind, corner(lo), corner(hi), 1.0 / dx).points();
    let inside = |x: &SVector<f64, D>| hole.is_some_and(|(a, b)| x.iter().all(|&c| c >= a && c < b));
    points.into_iter().filter(|x| !inside(x)).map(|x| (x, eta * dx)).collect()
}

/// Candidates tested per pair found, for the particles `parts` (in Morton order).
fn candidates_per_pair<const D: usize, K: Kernel<D>>(parts: &[(SVector<f64, D>, f64)], kernel: &K) -> (f64, usize) {
    let x: Vec<_> = parts.iter().map(|p| p.0).collect();
    let h: Vec<_> = parts.iter().map(|p| p.1).collect();
    let sys = system::<D>(&x, &h, &[]);
    let mut nbrs = Neighbours::new();
    nbrs.update(&sys, kernel, Execution::Serial).expect("no coincident particles");
    (nbrs.candidate_tests() as f64 / nbrs.pair_count() as f64, nbrs.pair_count())
}

/// A blast wave spans a factor 10 in $h$: a block of spacing 0.1 inside a
/// lattice of spacing 1. A search bounded by the largest $h$ (a cell list
/// one largest support wide) tests about $10^D$ times more candidates per
/// fine pair; the tree follows the local $h$. Measured: 2D 8.4 candidates
/// per pair against 5.5 and 6.2 on the uniform lattices, 3D 24.3 against
/// 8.3 and 9.9 (the leaves that mix both spacings at the block's faces
/// cost the difference); with every leaf bounded by the largest $h$
/// instead, 2D gives 39 and the test fails.
#[test]
fn candidates_follow_the_local_smoothing_length() {
    fn run<const D: usize, K: Kernel<D>>(kernel: K, side: f64, block: (f64, f64)) {
        let eta = 1.2;
        let coarse = lattice::<D>(0.0, side, 1.0, eta, None);
        let fine = lattice::<D>(block.0, block.1, 0.1, eta, None);
        let mut mixed = lattice::<D>(0.0, side, 1.0, eta, Some(block));
        mixed.extend(fine.iter().copied());
        let sort = |v: Vec<_>| morton_sorted::<D>(v, 0.0, side);
        let (uniform_coarse, _) = candidates_per_pair(&sort(coarse), &kernel);
        let fine_sorted = morton_sorted::<D>(fine, block.0, block.1);
        let (uniform_fine, _) = candidates_per_pair(&fine_sorted, &kernel);
        let (spread, pairs) = candidates_per_pair(&sort(mixed), &kernel);
        let uniform = uniform_coarse.max(uniform_fine);
        assert!(pairs > 10_000, "{D}D: {pairs} pairs are too few for the test to mean anything");
        assert!(
            spread <= 4.0 * uniform,
            "{D}D: {spread:.2} candidates per pair with h spanning 10x, against {uniform_coarse:.2} and \
             {uniform_fine:.2} on the uniform lattices"
        );
    }
    run::<2, _>(Quintic, 40.0, (15.0, 25.0));
    run::<3, _>(CubicSpline, 14.0, (5.0, 9.0));
}
