//! Localized defects (docs/model.md §6, §14, Eqs. 15–21): rectangular spalls on a
//! raceway or a ball, with the finite size of the ball.
//!
//! Everything happens in the rolling plane of one contact, spanned by the
//! contact normal ê (from the ball centre towards the contact) and the
//! rolling direction e_θ. There the ball is a circle of radius R_b and the
//! raceway a circle of radius R_race = R_c / cos α (Meusnier: the normal
//! curvature along the parallel through the contact, R_c its distance from
//! the axis), concave for the outer race and convex for the inner. A pit of
//! depth h spans ±ψ_e of that circle. The interference of a ball point is its
//! overlap with the profile measured along the ray from the race's centre of
//! curvature; its maximum sits at ψ = 0 while the ball centre is off the pit,
//! and at the pit's edges (corner contacts) or its bottom while it is over
//! it. Each edge with positive overlap is a contact of its own, so the ball
//! can touch both edges at once; its force K δ^1.5 acts from the contact
//! point towards the ball centre, at an angle to the nominal normal whose
//! tangential part speeds the ball up at the entry edge and slows it at the
//! exit edge (Eqs. 20–21).
//!
//! Edges may be rounded (radius r_e, `defect.edge_radius_m`): each edge is
//! then a lip, a circle of radius r_e tangent to the land and to the pit's
//! wall, and its interference is the normal approach of two circles,
//! R_b + r_e − |B − C_e| — the gradient of the overlap with respect to the
//! ball centre is the unit force direction, so the lip contact is
//! conservative. With r_e = 0 the edge is the paper's knife edge and its
//! interference the overlap along the ray through the corner (Eqs. 18–19);
//! that measure exceeds the normal approach by 1/cos of the angle between
//! the ray and the force, so the knife edge is not exactly conservative.
//! The pit bottom is the raceway offset by h along its normal (the same
//! groove centre, groove radius fD + h): its interference is δ − h along ê,
//! and its Hertz constants follow from its own curvature (`bottom_hertz`).
//!
//! All overlaps are written as the nominal deflection δ minus small terms,
//! never as differences of radii, so that f32 keeps them to a fraction of a
//! nanometre.

use super::real::Real;

/// Which surface of one contact carries the pit.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Surface {
    /// The raceway: `concave` for the outer race, convex for the inner.
    Race { concave: bool },
    Ball { concave_race: bool },
}

/// The pit as the contact sees it, in the rolling plane: angles about the
/// race's curvature centre (race spalls) or the ball centre (ball spalls),
/// measured from the ray through the ball centre.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PitShape<T> {
    /// Angle of the pit centre ψ_c and the pit's half-angle ψ_e.
    pub centre: T,
    pub half_width: T,
    pub depth: T,
    /// Radius of the rounded edges (m); 0: knife edges.
    pub edge_radius: T,
    /// The ball as a point (older models).
    pub point_mass: bool,
    /// Material standing proud of the nominal surfaces here (waviness,
    /// roughness; `RaceMotion::profile`): it lifts land, lips and bottom
    /// alike, so it adds to every point's interference as it adds to the
    /// raceway's deflection, and the `delta` given includes it; the ball
    /// centre's distance from the curvature centre does not.
    pub profile: T,
}

/// One point where a pitted contact carries load, in the rolling plane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PitPoint<T> {
    /// Interference (m); positive means contact.
    pub overlap: T,
    /// Unit direction of the force on the ball: components along ê and e_θ.
    pub dir_n: T,
    pub dir_t: T,
    /// The contact point (on the undeformed surface the ball presses into)
    /// relative to the ball centre, along ê and e_θ.
    pub arm_n: T,
    pub arm_t: T,
}

/// The contact points of a ball whose nominal contact lies over a pit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PitContacts<T> {
    /// Edge at the lower angle (ψ_c − ψ_e) and at the higher (ψ_c + ψ_e).
    pub low_edge: Option<PitPoint<T>>,
    pub high_edge: Option<PitPoint<T>>,
    pub bottom: Option<PitPoint<T>>,
    /// Signed overlaps of the two edges (for detecting the first touch).
    pub low_overlap: T,
    pub high_overlap: T,
}

impl<T: Real> PitPoint<T> {
    /// A point whose force passes through the ball centre, the contact at
    /// distance R_b − overlap from it.
    #[inline(always)]
    fn central(overlap: T, dir_n: T, dir_t: T, r_b: T) -> Self {
        let arm = r_b - overlap;
        Self { overlap, dir_n, dir_t, arm_n: -dir_n * arm, arm_t: -dir_t * arm }
    }
}

/// Ball point on the ray at angle ψ from the race's curvature centre, for a
/// ball centre at distance `d_b` (2-D rolling-plane geometry); None when the
/// ray misses the ball. The knife edge.
#[inline(always)]
fn race_ray<T: Real>(delta: T, d_b: T, r_b: T, psi: T, concave: bool) -> Option<PitPoint<T>> {
    let (s, c) = psi.sin_cos_acc();
    let q = d_b * d_b * s * s;
    let disc = r_b * r_b - q;
    if disc < T::zero() {
        return None;
    }
    let root = disc.sqrt();
    let half = (psi * T::c(0.5)).sin_acc();
    let chord = T::c(2.0) * d_b * half * half;
    // ρ_far − R_race (concave) or R_race − ρ_near (convex), as δ minus small terms.
    let overlap = if concave { delta - chord - q / (r_b + root) } else { delta + chord - q / (r_b + root) };
    // The ball point P and the force direction (B − P)/R_b, in (n, t) where n
    // runs from the curvature centre through the ball centre.
    let (rho_cos_minus_d, rho_sin) = if concave {
        // ρ = d cosψ + root: ρ cosψ − d = −d sin²ψ + root cosψ
        (-d_b * s * s + root * c, (d_b * c + root) * s)
    } else {
        (-d_b * s * s - root * c, (d_b * c - root) * s)
    };
    let (fn_, ft) = (-rho_cos_minus_d / r_b, -rho_sin / r_b);
    // n is +ê for the concave race (centre behind the ball), −ê for the convex one.
    let dir_n = if concave { fn_ } else { -fn_ };
    Some(PitPoint::central(overlap, dir_n, ft, r_b))
}

/// A rounded race edge: the lip circle of radius r_e centred at distance
/// ρ_c = R_race ± r_e from the curvature centre, at angle `psi_f`; its
/// normal approach to the ball, R_b + r_e − |B − C_e| (plus the profile:
/// `delta` includes it, `geom` is δ without it).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn race_lip<T: Real>(delta: T, geom: T, d_b: T, r_b: T, r_race: T, psi_f: T, r_e: T, concave: bool) -> PitPoint<T> {
    let rho_c = if concave { r_race + r_e } else { r_race - r_e };
    // |B − C_e|² = s0² + 4 d ρ_c sin²(ψ_f/2), s0 = R_b + r_e − δ = |d − ρ_c|.
    let s0 = r_b + r_e - geom;
    let half = (psi_f * T::c(0.5)).sin_acc();
    let q = T::c(4.0) * d_b * rho_c * half * half;
    let l = (s0 * s0 + q).sqrt();
    let overlap = delta - q / (s0 + l);
    // (B − C_e)/|B − C_e| in (n, t): n = (d − ρ_c) + 2 ρ_c sin²(ψ_f/2).
    let chord = T::c(2.0) * rho_c * half * half;
    let un = (if concave { -s0 } else { s0 } + chord) / l;
    let ut = -rho_c * psi_f.sin_acc() / l;
    PitPoint::central(overlap, if concave { un } else { -un }, ut, r_b)
}

/// Overlap of a ball point at angle φ from ê (on the ball's own circle of
/// radius `r`) with the unpitted race; used for spalls on the ball.
#[inline(always)]
fn ball_ray<T: Real>(delta: T, d_b: T, r_b: T, phi: T, concave_race: bool) -> PitPoint<T> {
    let half = (phi * T::c(0.5)).sin_acc();
    let k = T::c(4.0) * d_b * r_b * half * half;
    let (s, c) = phi.sin_cos_acc();
    // overlap = δ − (a − √(a² − k)) (concave) or δ − (√(a² + k) − a) (convex).
    let overlap = if concave_race {
        let a = d_b + r_b;
        let root = (a * a - k).max(T::zero()).sqrt();
        delta - k / (a + root)
    } else {
        let a = d_b - r_b;
        let root = (a * a + k).sqrt();
        delta - k / (root + a)
    };
    PitPoint::central(overlap, -c, -s, r_b)
}

/// A rounded edge of a ball spall: the lip circle of radius r_e centred at
/// R_b − r_e from the ball centre, at angle `phi_f`, against the race
/// circle. Its normal runs through the lip centre and the race's curvature
/// centre, not through the ball centre: the force has a moment.
#[inline(always)]
fn ball_lip<T: Real>(delta: T, d_b: T, r_b: T, r_race: T, phi_f: T, r_e: T, concave_race: bool) -> PitPoint<T> {
    let rl = r_b - r_e;
    let half = (phi_f * T::c(0.5)).sin_acc();
    let k = T::c(4.0) * d_b * rl * half * half;
    let (s, c) = phi_f.sin_cos_acc();
    if concave_race {
        // Race centre O at −d ê: |C − O|² = (d + R_b − r_e)² − k; overlap |C − O| + r_e − R_race.
        let a = d_b + rl;
        let l = (a * a - k).max(T::zero()).sqrt();
        let overlap = delta - k / (a + l);
        let (dn, dt) = ((-d_b - rl * c) / l, -rl * s / l);
        PitPoint { overlap, dir_n: dn, dir_t: dt, arm_n: -d_b - r_race * dn, arm_t: -r_race * dt }
    } else {
        // O at +d ê: |C − O|² = (d − R_b + r_e)² + k; overlap R_race + r_e − |C − O|.
        let a = d_b - rl;
        let l = (a * a + k).sqrt();
        let overlap = delta - k / (l + a);
        let (dn, dt) = ((rl * c - d_b) / l, rl * s / l);
        PitPoint { overlap, dir_n: dn, dir_t: dt, arm_n: d_b + r_race * dn, arm_t: r_race * dt }
    }
}

/// Distance from the race's curvature centre to the ball centre.
#[inline(always)]
pub fn centre_distance<T: Real>(delta: T, r_b: T, r_race: T, concave: bool) -> T {
    if concave {
        r_race - r_b + delta
    } else {
        r_race + r_b - delta
    }
}

/// Angular offset of a lip's centre from its edge, beyond the pit: the lip
/// reaches that far onto the land, so the pit's influence does too.
#[inline(always)]
pub fn lip_offset<T: Real>(surface: Surface, r_b: T, r_race: T, r_e: T) -> T {
    match surface {
        Surface::Race { concave } => (r_e / if concave { r_race + r_e } else { r_race - r_e }).asin_acc(),
        Surface::Ball { .. } => (r_e / (r_b - r_e)).asin_acc(),
    }
}

/// Contact points of a ball whose nominal contact (ψ = 0) lies inside the
/// pit [ψ_c − ψ_e, ψ_c + ψ_e], or over one of its rounded lips; None when
/// it lies beyond them (nominal contact). `delta` is the nominal deflection.
#[inline(always)]
pub fn pit_contacts<T: Real>(surface: Surface, delta: T, r_b: T, r_race: T, pit: &PitShape<T>) -> Option<PitContacts<T>> {
    let lo = pit.centre - pit.half_width;
    let hi = pit.centre + pit.half_width;
    let r_e = pit.edge_radius;
    let rounded = r_e > T::zero() && !pit.point_mass;
    let reach = if rounded { lip_offset(surface, r_b, r_race, r_e) } else { T::zero() };
    if !(lo - reach < T::zero() && hi + reach > T::zero()) {
        return None;
    }
    let depth = pit.depth;
    // δ without the profile: the ball centre's place, for the geometry.
    let geom = delta - pit.profile;
    let over_bottom = lo < T::zero() && hi > T::zero();
    let bottom_overlap = delta - depth;
    // The bottom contact lies on the raceway (race spall: h deeper) along ê.
    let bottom = (over_bottom && bottom_overlap > T::zero()).then(|| match surface {
        Surface::Race { .. } => PitPoint::central(bottom_overlap, -T::one(), T::zero(), r_b),
        Surface::Ball { .. } => PitPoint { overlap: bottom_overlap, dir_n: -T::one(), dir_t: T::zero(), arm_n: r_b - delta, arm_t: T::zero() },
    });
    if pit.point_mass {
        // The ball as a point: the pit only adds clearance under its centre.
        return Some(PitContacts { low_edge: None, high_edge: None, bottom, low_overlap: -depth, high_overlap: -depth });
    }
    let (low, high) = match surface {
        Surface::Race { concave } => {
            let d_b = centre_distance(geom, r_b, r_race, concave);
            if rounded {
                (Some(race_lip(delta, geom, d_b, r_b, r_race, lo - reach, r_e, concave)), Some(race_lip(delta, geom, d_b, r_b, r_race, hi + reach, r_e, concave)))
            } else {
                (race_ray(delta, d_b, r_b, lo, concave), race_ray(delta, d_b, r_b, hi, concave))
            }
        }
        Surface::Ball { concave_race } => {
            let d_b = centre_distance(geom, r_b, r_race, concave_race);
            if rounded {
                (Some(ball_lip(delta, d_b, r_b, r_race, lo - reach, r_e, concave_race)), Some(ball_lip(delta, d_b, r_b, r_race, hi + reach, r_e, concave_race)))
            } else {
                (Some(ball_ray(delta, d_b, r_b, lo, concave_race)), Some(ball_ray(delta, d_b, r_b, hi, concave_race)))
            }
        }
    };
    let neg = -r_b;
    let low_overlap = low.map_or(neg, |p| p.overlap);
    let high_overlap = high.map_or(neg, |p| p.overlap);
    Some(PitContacts {
        low_edge: low.filter(|p| p.overlap > T::zero()),
        high_edge: high.filter(|p| p.overlap > T::zero()),
        bottom,
        low_overlap,
        high_overlap,
    })
}

/// Hertz constants of the pit bottom relative to the raceway's, from the
/// principal radii of the summed curvature (rolling, across) of each: the
/// ratio of the stiffnesses K_b/K and of the major semi-axes a_b/a at equal
/// load, with Hamrock and Brewe's fits (docs/model.md §3; E' cancels).
#[inline(always)]
pub fn hertz_ratio<T: Real>(rx: T, ry: T, rx_b: T, ry_b: T) -> (T, T) {
    let fit = |rx: T, ry: T| {
        let ratio = ry / rx;
        let k = T::c(1.0339) * ratio.powf(T::c(0.636));
        let e = T::c(1.0003) + T::c(0.5968) / ratio;
        let f = T::c(1.5277) + T::c(0.6023) * ratio.ln();
        let r = rx * ry / (rx + ry);
        // K ∝ k √(𝓔R) / 𝓕^1.5, a ∝ (k² 𝓔 R)^⅓.
        (k * (e * r).sqrt() / (f * f.sqrt()), k * k * e * r)
    };
    let (k0, a0) = fit(rx, ry);
    let (k1, a1) = fit(rx_b, ry_b);
    (k1 / k0, (a1 / a0).powf(T::c(1.0 / 3.0)))
}

/// The bottom's contact: K_b/K, a_b/a, and the radius of its groove across
/// the contact (the line the traction strips follow). `r_race` is the race's
/// radius of curvature along the rolling direction, `groove` fD.
#[inline(always)]
pub fn bottom_hertz<T: Real>(surface: Surface, r_b: T, r_race: T, groove: T, depth: T) -> (T, T, T) {
    let inv = |x: T| T::one() / x;
    let (concave, ball_r, race_r, groove_b) = match surface {
        // The race bottom: rolling radius R ± h, groove fD + h.
        Surface::Race { concave } => (concave, r_b, if concave { r_race + depth } else { r_race - depth }, groove + depth),
        // The ball's bottom: a sphere of radius R_b − h on the unchanged race.
        Surface::Ball { concave_race } => (concave_race, r_b - depth, r_race, groove),
    };
    let rx = |b: T, r: T| inv(inv(b) + if concave { -inv(r) } else { inv(r) });
    let ry = |b: T, g: T| inv(inv(b) - inv(g));
    let (ks, ka) = hertz_ratio(rx(r_b, r_race), ry(r_b, groove), rx(ball_r, race_r), ry(ball_r, groove_b));
    let radius = match surface {
        Surface::Race { .. } => groove_b,
        Surface::Ball { .. } => groove,
    };
    (ks, ka, radius)
}

/// Brute force: the largest overlap over `n` points of the ball's circle,
/// sampled evenly over the quarter of it that faces the race (the rest cannot
/// touch), and where it sits, from absolute coordinates in f64 — the
/// reference the closed forms are tested against.
pub fn sampled_max_overlap(surface: Surface, delta: f64, r_b: f64, r_race: f64, centre: f64, half_width: f64, depth: f64, n: usize) -> (f64, f64) {
    let (lo, hi) = (centre - half_width, centre + half_width);
    let mut best = (f64::NEG_INFINITY, 0.0);
    match surface {
        Surface::Race { concave } => {
            let d = centre_distance(delta, r_b, r_race, concave);
            // The ball's far side (concave race) or near side (convex) faces the race.
            let facing = if concave { 0.0 } else { std::f64::consts::PI };
            for i in 0..n {
                let phi = facing + std::f64::consts::FRAC_PI_4 * (2.0 * i as f64 / n as f64 - 1.0);
                // Ball point relative to the race's curvature centre; n axis through the ball centre.
                let (pn, pt) = (d + r_b * phi.cos(), r_b * phi.sin());
                let rho = pn.hypot(pt);
                let psi = pt.atan2(pn);
                let pit = psi > lo && psi < hi;
                let ov = if concave {
                    rho - (r_race + if pit { depth } else { 0.0 })
                } else {
                    (r_race - if pit { depth } else { 0.0 }) - rho
                };
                if ov > best.0 {
                    best = (ov, psi);
                }
            }
        }
        Surface::Ball { concave_race } => {
            let d = centre_distance(delta, r_b, r_race, concave_race);
            for i in 0..n {
                let phi = std::f64::consts::FRAC_PI_4 * (2.0 * i as f64 / n as f64 - 1.0);
                let r = if phi > lo && phi < hi { r_b - depth } else { r_b };
                // Ball centre at the origin, ê along +n; race centre behind (concave) or ahead.
                let (pn, pt) = (r * phi.cos(), r * phi.sin());
                let ov = if concave_race { (pn + d).hypot(pt) - r_race } else { r_race - (pn - d).hypot(pt) };
                if ov > best.0 {
                    best = (ov, phi);
                }
            }
        }
    }
    best
}

/// Brute force for rounded edges: the deepest penetration of one body into
/// the other over `n` points per piece of the pitted profile's boundary —
/// land, lip arcs, walls, bottom — from absolute coordinates in f64. For a
/// race spall the profile's points into the ball (R_b − |Q − B|); for a ball
/// spall the ball profile's points into the race. For smooth pieces this is
/// the normal approach, the quantity the lip closed forms give.
pub fn sampled_penetration(surface: Surface, delta: f64, r_b: f64, r_race: f64, pit: &PitShape<f64>, n: usize) -> f64 {
    use std::f64::consts::FRAC_PI_4;
    let (lo, hi, h, r_e) = (pit.centre - pit.half_width, pit.centre + pit.half_width, pit.depth, pit.edge_radius);
    let (concave, surface_r, lip_r, bottom_r, span) = match surface {
        // Race: origin at the race's curvature centre, the ball centre at (d, 0).
        Surface::Race { concave } => {
            let (s, b) = if concave { (r_race + r_e, r_race + h) } else { (r_race - r_e, r_race - h) };
            (concave, r_race, s, b, 0.3)
        }
        // Ball: origin at the ball centre, ê along +x; only the quarter facing the race.
        Surface::Ball { concave_race } => (concave_race, r_b, r_b - r_e, r_b - h, FRAC_PI_4),
    };
    let d = centre_distance(delta, r_b, r_race, concave);
    let pen = |x: f64, y: f64| match surface {
        Surface::Race { .. } => r_b - (x - d).hypot(y),
        Surface::Ball { .. } if concave => (x + d).hypot(y) - r_race,
        Surface::Ball { .. } => r_race - (x - d).hypot(y),
    };
    let mut best = f64::NEG_INFINITY;
    // n points of the arc of radius r about c from angle a to b (inclusive).
    let arc = |best: &mut f64, c: (f64, f64), r: f64, a: f64, b: f64| {
        for k in 0..n {
            let t = a + (b - a) * k as f64 / (n - 1) as f64;
            *best = best.max(pen(c.0 + r * t.cos(), c.1 + r * t.sin()));
        }
    };
    arc(&mut best, (0.0, 0.0), bottom_r, lo, hi);
    // Each lip: the circle of radius r_e tangent to the surface circle (its
    // centre on the circle of radius `lip_r`) and to the wall (its centre on
    // the line parallel to the wall ray, r_e from it on the land's side).
    let mut land = [-span, span];
    for (edge, side) in [(lo, -1.0), (hi, 1.0)] {
        let (u, v) = ((edge.cos(), edge.sin()), (-side * edge.sin(), side * edge.cos()));
        let along = (lip_r * lip_r - r_e * r_e).sqrt();
        let c = (along * u.0 + r_e * v.0, along * u.1 + r_e * v.1);
        // The arc runs from the normal of the surface at its tangency (radial,
        // inwards where the solid lies outside the circle) to the wall's (−v).
        let outside = matches!(surface, Surface::Race { concave: true });
        let to_surface = if outside { (-c.1).atan2(-c.0) } else { c.1.atan2(c.0) };
        let to_wall = (-v.1).atan2(-v.0);
        let mut sweep = to_wall - to_surface;
        sweep -= std::f64::consts::TAU * (sweep / std::f64::consts::TAU).round();
        arc(&mut best, c, r_e, to_surface, to_surface + sweep);
        // The land ends where the lip meets it.
        land[if side > 0.0 { 1 } else { 0 }] = c.1.atan2(c.0);
        // The wall, from the lip's foot to the bottom.
        for k in 0..n {
            let rho = along + (bottom_r - along) * k as f64 / (n - 1) as f64;
            best = best.max(pen(rho * u.0, rho * u.1));
        }
    }
    arc(&mut best, (0.0, 0.0), surface_r, -span, land[0]);
    arc(&mut best, (0.0, 0.0), surface_r, land[1], span);
    best
}

#[cfg(test)]
mod tests;
