//! The quarter car as a model of the generic FMI 2.0 Co-Simulation layer (`fmi_export`):
//! value references mapped to the model, the step, the state as a flat list. The layer owns
//! the C API, the calling sequence, logging, FMU states and the checks of every value against
//! the model description (finite, within `[min, max]`, causality, variability).
#![forbid(unsafe_code)]

use crate::description::{self, vr};
use crate::model::{Params, QuarterCar, START, STATE_LEN};
use fmi_export::{Model, Outcome, Stage};

/// The largest communication step (s). With the parameters inside their declared ranges the
/// norm of the augmented `A·h` stays below about 1e7, so the matrix exponential takes a
/// bounded number of squarings (`model` tests the worst corner).
pub const MAX_STEP: f64 = 0.1;

#[derive(Clone, Debug)]
pub struct VehicleModel {
    car: QuarterCar,
}

fn param_slot(p: &mut Params, r: u32) -> Option<&mut f64> {
    Some(match r {
        vr::M_S => &mut p.m_s,
        vr::M_U => &mut p.m_u,
        vr::K_S => &mut p.k_s,
        vr::C_S => &mut p.c_s,
        vr::K_T => &mut p.k_t,
        vr::C_T => &mut p.c_t,
        vr::F_STATIC => &mut p.f_static,
        vr::ROAD_CLASS => &mut p.road_class,
        vr::ROAD_GD0 => &mut p.road_gd0,
        vr::ROAD_SPEED => &mut p.road_speed,
        vr::ROAD_SEED => &mut p.road_seed,
        vr::ROAD_EXTERNAL => &mut p.road_external,
        _ => return None,
    })
}

fn input_index(r: u32) -> Option<usize> {
    match r {
        vr::F_SEAT => Some(0),
        vr::Z_R_IN => Some(1),
        _ => None,
    }
}

#[cold]
fn name(r: u32) -> &'static str {
    description::DESCRIPTION.variable(r).map_or("?", |v| v.name)
}

/// The start values of the model description, which the generated table holds.
fn start_params() -> Outcome<Params> {
    let mut p = START;
    for v in description::DESCRIPTION.parameters() {
        let start = v
            .start
            .ok_or_else(|| format!("parameter {} has no start value", v.name))?;
        *param_slot(&mut p, v.vr)
            .ok_or_else(|| format!("{} is not a parameter of the model", v.name))? = start;
    }
    Ok(p)
}

/// The inputs at their start values, the car at rest.
fn start_inputs(car: &mut QuarterCar) {
    for v in description::DESCRIPTION.variables {
        if let (Some(j), Some(s)) = (input_index(v.vr), v.start) {
            car.set_input(j, s);
        }
    }
    car.settle();
}

impl Model for VehicleModel {
    const DESCRIPTION: &'static fmi_export::Description = description::DESCRIPTION;
    const STATE_LEN: usize = STATE_LEN;
    const MAX_STEP: f64 = MAX_STEP;

    fn new() -> Outcome<Self> {
        let mut car = QuarterCar::new(start_params()?)
            .map_err(|e| format!("the model description's start values: {e}"))?;
        start_inputs(&mut car);
        Ok(VehicleModel { car })
    }

    /// As `new`, keeping the road and the heights recorded of it (computed once per instance).
    fn reset(&mut self) -> Outcome {
        self.car
            .restart(start_params()?)
            .map_err(|e| format!("the model description's start values: {e}"))?;
        start_inputs(&mut self.car);
        Ok(())
    }

    /// Inputs staged, parameters in a copy: all values are applied or none.
    fn set_real(&mut self, vrs: &[u32], values: &[f64], stage: Stage) -> Outcome {
        let mut inputs = [None; 2];
        let mut params = None;
        for (&r, &value) in vrs.iter().zip(values) {
            if let Some(j) = input_index(r) {
                inputs[j] = Some(value);
            } else if let Some(slot) = param_slot(params.get_or_insert(*self.car.params()), r) {
                *slot = value;
            } else {
                return Err(format!(
                    "{} (vr {r}) is not settable: only inputs and parameters are",
                    name(r)
                ));
            }
        }
        if let Some(p) = params {
            self.car.set_params(p).map_err(|e| e.to_string())?;
        }
        for (j, v) in inputs.into_iter().enumerate() {
            if let Some(v) = v {
                self.car.set_input(j, v);
            }
        }
        if stage == Stage::Initialization {
            self.car.settle();
        }
        Ok(())
    }

    fn get_real(&self, r: u32, _stage: Stage) -> Outcome<f64> {
        let c = &self.car;
        Ok(match r {
            vr::X_FLOOR => c.x_floor(),
            vr::V_FLOOR => c.v_floor(),
            vr::A_FLOOR => c.a_floor(),
            vr::X_U => c.x_u(),
            vr::V_U => c.v_u(),
            vr::A_U => c.a_u(),
            vr::Z_R => c.z_r(),
            vr::D_TYRE => c.d_tyre(),
            vr::F_TYRE_STATIC => c.params().f_tyre_static(),
            vr::SAG_S => c.params().sag_s(),
            r => match input_index(r) {
                Some(j) => c.inputs()[j],
                None => {
                    let mut p = *c.params();
                    *param_slot(&mut p, r).ok_or_else(|| format!("unknown value reference {r}"))?
                }
            },
        })
    }

    fn enter_initialization_mode(&mut self) -> Outcome {
        self.car.settle();
        Ok(())
    }

    fn exit_initialization_mode(&mut self) -> Outcome {
        self.car.settle();
        Ok(())
    }

    fn do_step(&mut self, h: f64) -> Outcome {
        self.car.step(h)
    }

    fn set_input_derivatives(&mut self, vrs: &[u32], orders: &[i32], values: &[f64]) -> Outcome {
        let mut staged = [None; 2];
        for ((&r, &order), &value) in vrs.iter().zip(orders).zip(values) {
            let j = input_index(r).ok_or_else(|| {
                format!(
                    "{} (vr {r}) is not an input: only inputs have input derivatives",
                    name(r)
                )
            })?;
            if order != 1 {
                return Err(format!(
                    "derivative order {order} for {}: this FMU interpolates inputs to first order, so expected order 1",
                    name(r)
                ));
            }
            staged[j] = Some(value);
        }
        for (j, v) in staged.into_iter().enumerate() {
            if let Some(v) = v {
                self.car.set_input_derivative(j, v);
            }
        }
        Ok(())
    }

    /// Model Exchange: `[x_floor, x_u, v_floor, v_u]`, the description's state order.
    fn set_continuous_states(&mut self, x: &[f64]) -> Outcome {
        let z: [f64; 4] = x
            .try_into()
            .map_err(|_| format!("{} states: expected 4", x.len()))?;
        self.car.set_state(z);
        Ok(())
    }

    fn set_time(&mut self, t: f64) -> Outcome {
        self.car.set_time(t);
        Ok(())
    }

    fn save_state(&self, out: &mut [f64]) {
        self.car.save(out);
    }

    fn load_state(&mut self, state: &[f64]) -> Outcome {
        self.car.load(state)
    }
}

fmi_export::export_fmu!(VehicleModel);

#[cfg(test)]
mod tests {
    use super::*;

    /// The description's state vector (Model Exchange) is the model's `[x_s, x_u, ẋ_s, ẋ_u]`
    /// and the derivatives are their rates.
    #[test]
    fn the_described_states_are_the_models_state_vector() {
        let d = description::DESCRIPTION;
        assert_eq!(d.states, [vr::X_FLOOR, vr::X_U, vr::V_FLOOR, vr::V_U]);
        assert_eq!(d.derivatives, [vr::V_FLOOR, vr::V_U, vr::A_FLOOR, vr::A_U]);
    }

    /// `a_u` is the unsprung mass's row of `ż = A z + B₀ u + B₁ u̇`, the matrices the exact
    /// step is built from, at a random state, time and seat force.
    #[test]
    fn a_u_is_the_systems_row() {
        let mut m = VehicleModel::new().unwrap();
        m.set_time(1.37).unwrap();
        m.set_continuous_states(&[0.011, -0.004, 0.21, -0.33])
            .unwrap();
        m.set_real(&[vr::F_SEAT], &[-800.0], Stage::Simulation)
            .unwrap();
        let c = &m.car;
        let sys = crate::model::System::new(c.params());
        let u = [c.z_r(), -800.0 - c.params().f_static];
        let du = [c.road().velocity(1.37), 0.0];
        let z = c.state();
        let row = |i: usize| {
            (0..4).map(|j| sys.a[(i, j)] * z[j]).sum::<f64>()
                + (0..2)
                    .map(|j| sys.b0[(i, j)] * u[j] + sys.b1[(i, j)] * du[j])
                    .sum::<f64>()
        };
        for (vr, i) in [
            (vr::A_FLOOR, 2),
            (vr::A_U, 3),
            (vr::V_FLOOR, 0),
            (vr::V_U, 1),
        ] {
            let got = m.get_real(vr, Stage::Simulation).unwrap();
            assert!(
                (got - row(i)).abs() <= 1e-12 * row(i).abs().max(1.0),
                "vr {vr}: {got} vs {}",
                row(i)
            );
        }
    }
}
