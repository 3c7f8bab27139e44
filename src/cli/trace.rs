//! `hexa run --out`: the trace as CSV, one row per step (and the start): `t`, `behaviour`, for a
//! robot run the reference point, the CoG and heading, v and ω, the commanded velocity, each
//! leg's foot (global frame), contact and joint angles, the stability margin; then the
//! automaton's variables. Rows are formatted by the csv crate into the output's buffer, a whole
//! row at a time; the run says when the buffer goes to the file (`Output::sync`).

use super::output::{Buffer, Output};
use crate::exec::{Handle, Record};
use crate::ir::Compiled;
use crate::sema::model::{Model, Port, Value, VarId};
use crate::sim::{PlantState, RobotPlant};
use crate::syntax::ast::Type;

/// The trace being written.
pub struct Trace<'a> {
    model: &'a Model,
    /// The variables' columns, found once.
    vars: Vec<Handle>,
    output: Output,
    csv: csv::Writer<Buffer>,
    /// The plant's columns, between `behaviour` and the variables.
    plant_columns: Vec<String>,
    header_written: bool,
    row: Vec<String>,
}

fn fmt(x: f64) -> String {
    format!("{x}")
}

impl<'a> Trace<'a> {
    /// A trace into `output`, with the plant's columns (none for a closed automaton,
    /// [`robot_columns`] for a robot run).
    pub fn new(
        output: Output,
        model: &'a Model,
        code: &'a Compiled,
        plant_columns: Vec<String>,
    ) -> Trace<'a> {
        Trace {
            model,
            vars: (0..model.vars.len())
                .map(|v| Handle::var(model, code, VarId(v as u32)))
                .collect(),
            csv: csv::Writer::from_writer(output.buffer()),
            output,
            plant_columns,
            header_written: false,
            row: Vec::new(),
        }
    }

    /// Writes one row into the buffer (the header first): t, the behaviour, what `plant` pushes
    /// (the plant's columns), the variables.
    pub fn row<S>(
        &mut self,
        r: &Record<'_, S>,
        plant: impl FnOnce(&mut Vec<String>),
    ) -> csv::Result<()> {
        if !self.header_written {
            self.header_written = true;
            let mut header = vec!["t".to_string(), "behaviour".to_string()];
            header.extend(self.plant_columns.iter().cloned());
            header.extend(var_columns(self.model));
            self.csv.write_record(&header)?;
        }
        self.row.clear();
        self.row.push(fmt(r.t_s));
        self.row.push(r.mode_name());
        plant(&mut self.row);
        for h in &self.vars {
            match r.get(*h) {
                Value::Real(x) => self.row.push(fmt(x)),
                Value::Vec2([x, y]) => self.row.extend([fmt(x), fmt(y)]),
                Value::Bool(b) => self.row.push(fmt(if b { 1.0 } else { 0.0 })),
            }
        }
        self.csv.write_record(&self.row)?;
        // The flush moves the whole row into the output's buffer; no file is written.
        self.csv.flush()?;
        Ok(())
    }

    /// The output, to sync, commit or keep.
    pub fn output(&mut self) -> &mut Output {
        &mut self.output
    }

    /// The output, its writer done.
    pub fn into_output(self) -> Output {
        self.output
    }
}

/// The automaton's variables as columns: a vec2 `p` is `p.x`, `p.y`.
fn var_columns(model: &Model) -> Vec<String> {
    let mut cols = Vec::new();
    for v in &model.vars {
        match v.ty {
            Type::Vec2 => {
                cols.push(format!("{}.x", v.name));
                cols.push(format!("{}.y", v.name));
            }
            _ => cols.push(v.name.clone()),
        }
    }
    cols
}

/// The columns of a robot run.
pub fn robot_columns() -> Vec<String> {
    let mut h: Vec<String> = [
        "ref_x", "ref_y", "cog_x", "cog_y", "theta", "v", "omega", "ref_vx", "ref_vy",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    for leg in 1..=6 {
        for c in [
            "foot_x", "foot_y", "foot_z", "contact", "alpha", "beta", "gamma",
        ] {
            h.push(format!("leg{leg}_{c}"));
        }
    }
    h.push("margin".into());
    h
}

/// The values of [`robot_columns`] at a row.
pub fn robot_values(plant: &RobotPlant, r: &Record<'_, PlantState>, row: &mut Vec<String>) {
    let st = r.plant;
    let pose = st.robot.pose;
    let reference = plant.reference_global(st);
    let velocity = r
        .outputs()
        .vec2(Port::RobotReferenceVelocity)
        .unwrap_or([0.0, 0.0]);
    for x in [
        reference[0],
        reference[1],
        pose.x_m,
        pose.y_m,
        pose.theta_rad,
        st.v_mps,
        st.omega_radps,
        velocity[0],
        velocity[1],
    ] {
        row.push(fmt(x));
    }
    for leg in 0..6 {
        let f = st.robot.feet_global[leg];
        let q = st.robot.joints_rad[leg];
        for x in [f.x, f.y, f.z] {
            row.push(fmt(x));
        }
        row.push(if st.robot.contacts[leg] { "1" } else { "0" }.into());
        for x in [q.x, q.y, q.z] {
            row.push(fmt(x));
        }
    }
    row.push(fmt(st.robot.stability_margin_m));
}
