//! Mass, stiffness and damping matrices of the paper's eqs. (1)–(8), assembled from the list
//! of spring–damper links, so that `M ẍ + C ẋ + K x = F [x_b, ẋ_b]ᵀ`.

use super::{Mat8, Params, NDOF};
use nalgebra::SMatrix;

/// One spring–damper pair between two degrees of freedom (indices as in [`super::NDOF`]).
#[derive(Clone, Copy, Debug)]
pub struct Link {
    pub a: usize,
    pub b: usize,
    pub k: fn(&Params) -> f64,
    pub c: fn(&Params) -> f64,
}

/// The body's links (eqs. 1–8); the seat's link to the floor (`k_se`, `c_se`) is separate,
/// because the floor is an input, not a degree of freedom.
pub const LINKS: [Link; 8] = [
    Link {
        a: 1,
        b: 2,
        k: |p| p.k1,
        c: |p| p.c1,
    }, // head and neck – back
    Link {
        a: 2,
        b: 3,
        k: |p| p.k2,
        c: |p| p.c2,
    }, // back – upper torso
    Link {
        a: 3,
        b: 4,
        k: |p| p.k3,
        c: |p| p.c3,
    }, // upper torso – thorax
    Link {
        a: 4,
        b: 5,
        k: |p| p.k4,
        c: |p| p.c4,
    }, // thorax – diaphragm
    Link {
        a: 5,
        b: 6,
        k: |p| p.k5,
        c: |p| p.c5,
    }, // diaphragm – abdomen
    Link {
        a: 6,
        b: 7,
        k: |p| p.k6,
        c: |p| p.c6,
    }, // abdomen – thighs and pelvis
    Link {
        a: 2,
        b: 7,
        k: |p| p.k7,
        c: |p| p.c7,
    }, // back – thighs and pelvis
    Link {
        a: 7,
        b: 0,
        k: |p| p.k8,
        c: |p| p.c8,
    }, // thighs and pelvis – seat mass
];

fn assemble(p: &Params, coef: fn(&Link, &Params) -> f64, ground: f64) -> Mat8 {
    let mut m = Mat8::zeros();
    for l in &LINKS {
        let v = coef(l, p);
        m[(l.a, l.a)] += v;
        m[(l.b, l.b)] += v;
        m[(l.a, l.b)] -= v;
        m[(l.b, l.a)] -= v;
    }
    m[(0, 0)] += ground;
    m
}

/// Diagonal mass matrix `M` (kg).
pub fn mass_matrix(p: &Params) -> Mat8 {
    Mat8::from_diagonal(&p.masses().into())
}

/// Stiffness matrix `K` (N/m), the floor held still.
pub fn stiffness_matrix(p: &Params) -> Mat8 {
    assemble(p, |l, p| (l.k)(p), p.k_se)
}

/// Damping matrix `C` (N·s/m), the floor held still.
pub fn damping_matrix(p: &Params) -> Mat8 {
    assemble(p, |l, p| (l.c)(p), p.c_se)
}

/// Input matrix `F` (columns: per m of `x_b`, per m/s of `v_b`): the floor acts on the seat only.
pub fn input_matrix(p: &Params) -> SMatrix<f64, NDOF, 2> {
    let mut f = SMatrix::<f64, NDOF, 2>::zeros();
    f[(0, 0)] = p.k_se;
    f[(0, 1)] = p.c_se;
    f
}
