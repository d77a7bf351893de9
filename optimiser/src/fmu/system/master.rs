//! The system's fixed-step master: one instance of every component, coupled as libcosim's
//! fixed-step algorithm couples them (Jacobi): every component steps from the values
//! exchanged at the start of the step, its connected inputs held over it.
//!
//! The sequence, for `n` components:
//!
//! 1. every component: `fmi2SetupExperiment`, `fmi2EnterInitializationMode`;
//! 2. `n` times: every component is given the connected values last read (none the first
//!    time), then its connected outputs are read; so an initial value crosses up to `n`
//!    components before the start;
//! 3. every component is given the values read last, `fmi2ExitInitializationMode`, then its
//!    connected outputs are read;
//! 4. each step from `t` to `t + h`: every component is given the connected values read at
//!    `t`, steps, and its connected outputs are read at `t + h`.
//!
//! A connection's value therefore reaches its input one step late: the coupling error is
//! first order in the step. Inputs a study binds to the floor (the components' unconnected
//! inputs) are set as for a single FMU; their derivatives go to the components that can
//! interpolate, and the others hold them.
//!
//! Every exchange is one `fmi2SetReal`/`fmi2GetReal` a component: the connections are
//! grouped by component at start-up, and so is each list of system value references a study
//! sets or reads (on its first use; a study uses the same few lists at every step).

use super::{Link, System};
use crate::fmu::{CallError, UnitInstance};

/// What each component exchanges: the value references it is read at and given, with the
/// connections they belong to.
struct Ports {
    out_vrs: Vec<u32>,
    out_links: Vec<usize>,
    in_vrs: Vec<u32>,
    in_links: Vec<usize>,
    /// Scratch for the values given.
    in_values: Vec<f64>,
    out_values: Vec<f64>,
}

/// A list of system value references split by component.
struct Grouped {
    vrs: Vec<u32>,
    parts: Vec<Part>,
}

/// The part of a [`Grouped`] list in one component: its value references, where each stands
/// in the list, and scratch for the values and orders passed.
struct Part {
    c: usize,
    vrs: Vec<u32>,
    at: Vec<usize>,
    values: Vec<f64>,
    orders: Vec<i32>,
}

/// Lists kept grouped; a study uses four or five.
const GROUPS: usize = 16;

pub struct SystemInstance<'a> {
    system: &'a System,
    units: Vec<UnitInstance<'a>>,
    ports: Vec<Ports>,
    groups: Vec<Grouped>,
    /// The value each connection carries, as last read from its output.
    carried: Vec<f64>,
    /// Whether `carried` has been read since the start (or the last reset).
    exchanged: bool,
}

/// `e` from component `name`, said so.
fn within(name: &str, e: CallError) -> CallError {
    CallError {
        call: e.call,
        status: e.status,
        message: Some(match e.message {
            Some(m) => format!("component {name}: {m}"),
            None => format!("component {name}"),
        }),
    }
}

fn unknown(call: &'static str, vr: u32) -> CallError {
    CallError {
        call,
        status: "refused",
        message: Some(format!(
            "value reference {vr} is not a variable of the system"
        )),
    }
}

impl<'a> SystemInstance<'a> {
    /// An instance of every component, named `name.component`, with the SSD's parameter
    /// values set.
    pub fn new(system: &'a System, name: &str, echo_log: bool) -> Result<Self, CallError> {
        let units = system
            .components
            .iter()
            .map(|c| {
                UnitInstance::new(&c.unit, &format!("{name}.{}", c.name), echo_log)
                    .map_err(|e| within(&c.name, e))
            })
            .collect::<Result<Vec<_>, _>>()?;
        let ports = (0..system.components.len())
            .map(|c| {
                let out: Vec<(usize, &Link)> = system
                    .links
                    .iter()
                    .enumerate()
                    .filter(|(_, l)| l.from.0 == c)
                    .collect();
                let inp: Vec<(usize, &Link)> = system
                    .links
                    .iter()
                    .enumerate()
                    .filter(|(_, l)| l.to.0 == c)
                    .collect();
                Ports {
                    out_vrs: out.iter().map(|(_, l)| l.from.1).collect(),
                    out_links: out.iter().map(|(i, _)| *i).collect(),
                    in_vrs: inp.iter().map(|(_, l)| l.to.1).collect(),
                    in_links: inp.iter().map(|(i, _)| *i).collect(),
                    in_values: vec![0.0; inp.len()],
                    out_values: vec![0.0; out.len()],
                }
            })
            .collect();
        let mut inst = SystemInstance {
            system,
            units,
            ports,
            groups: Vec::new(),
            carried: vec![0.0; system.links.len()],
            exchanged: false,
        };
        inst.bind()?;
        Ok(inst)
    }

    /// The SSD's parameter values.
    fn bind(&mut self) -> Result<(), CallError> {
        for (u, c) in self.units.iter_mut().zip(&self.system.components) {
            for &(vr, v) in &c.bindings {
                u.set_real(&[vr], &[v]).map_err(|e| within(&c.name, e))?;
            }
        }
        Ok(())
    }

    fn each(
        &mut self,
        mut f: impl FnMut(&mut UnitInstance<'a>) -> Result<(), CallError>,
    ) -> Result<(), CallError> {
        for (u, c) in self.units.iter_mut().zip(&self.system.components) {
            f(u).map_err(|e| within(&c.name, e))?;
        }
        Ok(())
    }

    /// Every component's connected inputs given the values carried.
    fn give(&mut self) -> Result<(), CallError> {
        if !self.exchanged {
            return Ok(());
        }
        for ((u, p), c) in self
            .units
            .iter_mut()
            .zip(&mut self.ports)
            .zip(&self.system.components)
        {
            if p.in_vrs.is_empty() {
                continue;
            }
            for (v, &l) in p.in_values.iter_mut().zip(&p.in_links) {
                *v = self.carried[l];
            }
            u.set_real(&p.in_vrs, &p.in_values)
                .map_err(|e| within(&c.name, e))?;
        }
        Ok(())
    }

    /// Every component's connected outputs read into the values carried.
    fn read(&mut self) -> Result<(), CallError> {
        for ((u, p), c) in self
            .units
            .iter_mut()
            .zip(&mut self.ports)
            .zip(&self.system.components)
        {
            if p.out_vrs.is_empty() {
                continue;
            }
            u.get_real(&p.out_vrs, &mut p.out_values)
                .map_err(|e| within(&c.name, e))?;
            for (v, &l) in p.out_values.iter().zip(&p.out_links) {
                self.carried[l] = *v;
            }
        }
        self.exchanged = true;
        Ok(())
    }

    pub fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> Result<(), CallError> {
        self.each(|u| u.setup_experiment(start, stop))
    }

    pub fn enter_initialization_mode(&mut self) -> Result<(), CallError> {
        self.each(|u| u.enter_initialization_mode())?;
        for _ in 0..self.units.len() {
            self.give()?;
            self.read()?;
        }
        Ok(())
    }

    pub fn exit_initialization_mode(&mut self) -> Result<(), CallError> {
        self.give()?;
        self.each(|u| u.exit_initialization_mode())?;
        self.read()
    }

    pub fn terminate(&mut self) -> Result<(), CallError> {
        self.each(|u| u.terminate())
    }

    /// Every component reset, the SSD's parameter values set again.
    pub fn reset(&mut self) -> Result<(), CallError> {
        self.each(|u| u.reset())?;
        self.exchanged = false;
        self.bind()
    }

    /// One step of every component from `t` to `t + h`, each from the values read at `t`.
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<(), CallError> {
        self.give()?;
        self.each(|u| u.do_step(t, h))?;
        self.read()
    }

    fn at(&self, call: &'static str, vr: u32) -> Result<(usize, u32), CallError> {
        self.system
            .refs
            .get(vr as usize)
            .copied()
            .ok_or_else(|| unknown(call, vr))
    }

    /// The index in `groups` of `vrs` split by component, split now if new.
    fn group(&mut self, call: &'static str, vrs: &[u32]) -> Result<usize, CallError> {
        if let Some(i) = self.groups.iter().position(|g| g.vrs == vrs) {
            return Ok(i);
        }
        let mut parts: Vec<Part> = Vec::new();
        for (i, &vr) in vrs.iter().enumerate() {
            let (c, r) = self.at(call, vr)?;
            let part = match parts.iter().position(|p| p.c == c) {
                Some(p) => &mut parts[p],
                None => {
                    parts.push(Part {
                        c,
                        vrs: vec![],
                        at: vec![],
                        values: vec![],
                        orders: vec![],
                    });
                    parts.last_mut().expect("pushed")
                }
            };
            part.vrs.push(r);
            part.at.push(i);
            part.values.push(0.0);
            part.orders.push(0);
        }
        if self.groups.len() == GROUPS {
            self.groups.remove(0);
        }
        self.groups.push(Grouped {
            vrs: vrs.to_vec(),
            parts,
        });
        Ok(self.groups.len() - 1)
    }

    /// One `fmi2SetReal` a component.
    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), CallError> {
        assert_eq!(vrs.len(), values.len());
        let g = self.group("fmi2SetReal", vrs)?;
        for p in &mut self.groups[g].parts {
            for (v, &i) in p.values.iter_mut().zip(&p.at) {
                *v = values[i];
            }
            self.units[p.c]
                .set_real(&p.vrs, &p.values)
                .map_err(|e| within(&self.system.components[p.c].name, e))?;
        }
        Ok(())
    }

    /// One `fmi2GetReal` a component.
    pub fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<(), CallError> {
        assert_eq!(vrs.len(), values.len());
        let g = self.group("fmi2GetReal", vrs)?;
        for p in &mut self.groups[g].parts {
            self.units[p.c]
                .get_real(&p.vrs, &mut p.values)
                .map_err(|e| within(&self.system.components[p.c].name, e))?;
            for (v, &i) in p.values.iter().zip(&p.at) {
                values[i] = *v;
            }
        }
        Ok(())
    }

    /// Derivatives for the components that can interpolate their inputs (one
    /// `fmi2SetRealInputDerivatives` each); the others hold.
    pub fn set_input_derivatives(
        &mut self,
        vrs: &[u32],
        orders: &[i32],
        values: &[f64],
    ) -> Result<(), CallError> {
        assert!(vrs.len() == orders.len() && vrs.len() == values.len());
        let g = self.group("fmi2SetRealInputDerivatives", vrs)?;
        for p in &mut self.groups[g].parts {
            let comp = &self.system.components[p.c];
            if !comp.unit.description.can_interpolate_inputs {
                continue;
            }
            for ((v, o), &i) in p.values.iter_mut().zip(&mut p.orders).zip(&p.at) {
                (*v, *o) = (values[i], orders[i]);
            }
            self.units[p.c]
                .set_input_derivatives(&p.vrs, &p.orders, &p.values)
                .map_err(|e| within(&comp.name, e))?;
        }
        Ok(())
    }
}
