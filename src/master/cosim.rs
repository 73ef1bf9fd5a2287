//! Fixed-step co-simulation of one FMU with inputs from a CSV table.
//!
//! Algorithm (FMI 2.0 names; [`AnyInstance`](super::AnyInstance) maps them to FMI 3.0):
//! instantiate → `fmi2SetupExperiment(start, stop)` → set parameters (state Instantiated) →
//! `fmi2EnterInitializationMode` → set inputs at `start` → `fmi2ExitInitializationMode` →
//! record outputs at `start` → for k = 0…n−1: set inputs at t_k, `fmi2DoStep(t_k, h_k)`,
//! record outputs at t_{k+1} → `fmi2Terminate`.
//!
//! The grid is [`Grid`]: t_k = start + k·h, h_k = h except a last, shorter step that ends
//! exactly at `stop`, at most [`MAX_STEPS`](super::stepping::MAX_STEPS) steps. Inputs are
//! held constant over each step at their value at the step's start (the FMU is not asked to
//! interpolate inputs). Between CSV rows, continuous Real inputs are interpolated linearly
//! (default) or held ([`Interpolation::ZeroOrderHold`]); discrete Real, Integer, Boolean,
//! Enumeration and String inputs are always held — per variable, from its `variability` in
//! the modelDescription. Before the first row the first value is used, after the last row
//! the last value. Where two rows share a time (a jump), the later row applies from that
//! time on.
//!
//! A step that returns `fmi2Discard` with `fmi2Terminated = true` (FMI 3.0:
//! `terminateSimulation = true`) ends the run normally at the FMU's last successful time
//! (recorded when it is past the last point); any other Discard stops the run with the rows
//! so far and a message naming the time.
//!
//! Rows go to a [`RowSink`] as they are produced ([`run_to`]); [`run`] collects them.

use super::model_description::{Causality, ModelDescription, Variability, VariableType};
use super::output::{CsvFile, RowSink};
use super::stepping::{reached, Grid, StepEnd};
use super::{AnyFmu, AnyInstance, InstanceOptions, LogRecord, MasterError, Value};
use std::path::Path;

/// How continuous Real inputs are evaluated between the rows of the input table (every other
/// input is held).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Interpolation {
    #[default]
    Linear,
    ZeroOrderHold,
}

/// Input signals as read from a CSV: a non-decreasing `time` column and one column per input
/// variable, by name. The cells stay text until [`run`] binds each column to its variable
/// and parses it by that variable's type (so a String input keeps its text and an Integer
/// input refuses `1.7`).
#[derive(Debug, Clone, PartialEq)]
pub struct InputTable {
    pub names: Vec<String>,
    pub times: Vec<f64>,
    /// `cells[j][i]`: column `names[j]` in row i.
    cells: Vec<Vec<String>>,
    /// The line of the file each row starts on.
    lines: Vec<u64>,
    /// `"<path>: "` for messages about cells, or empty.
    origin: String,
}

impl InputTable {
    pub fn from_csv_path(path: &Path) -> Result<Self, MasterError> {
        let file = std::fs::File::open(path).map_err(|source| MasterError::Io {
            path: path.display().to_string(),
            source,
        })?;
        let origin = format!("{}: ", path.display());
        let mut table = Self::from_csv_reader(file).map_err(|e| match e {
            MasterError::Csv(m) => MasterError::Csv(format!("{origin}{m}")),
            other => other,
        })?;
        table.origin = origin;
        Ok(table)
    }

    /// Reads the table: the header (first column `time`, no name twice) and the times
    /// (finite, non-decreasing); the other cells are kept as text.
    pub fn from_csv_reader(reader: impl std::io::Read) -> Result<Self, MasterError> {
        let mut csv = csv::ReaderBuilder::new()
            .trim(csv::Trim::Headers)
            .from_reader(reader);
        let header = csv
            .headers()
            .map_err(|e| MasterError::Csv(e.to_string()))?
            .clone();
        if header.get(0) != Some("time") {
            return Err(MasterError::Csv(
                "the first column must be named \"time\"".into(),
            ));
        }
        for (j, name) in header.iter().enumerate() {
            if let Some(first) = header.iter().take(j).position(|n| n == name) {
                return Err(MasterError::Csv(format!(
                    "column {name:?} appears twice (columns {} and {})",
                    first + 1,
                    j + 1
                )));
            }
        }
        let names: Vec<String> = header.iter().skip(1).map(str::to_string).collect();
        let mut times = Vec::new();
        let mut lines = Vec::new();
        let mut cells = vec![Vec::new(); names.len()];
        for record in csv.records() {
            let record = record.map_err(|e| MasterError::Csv(e.to_string()))?;
            let line = record.position().map_or(0, |p| p.line());
            let text = record.get(0).unwrap_or("");
            let t = match Value::parse(VariableType::Real, text) {
                Ok(Value::Real(t)) => t,
                Ok(_) => unreachable!("a Real parses to Value::Real"),
                Err(e) => {
                    return Err(MasterError::Csv(format!(
                        "line {line}, column 1 (\"time\"): {e}"
                    )))
                }
            };
            if let Some(&prev) = times.last() {
                if t < prev {
                    return Err(MasterError::Csv(format!(
                        "line {line}: time {t} is before the previous row's {prev}"
                    )));
                }
            }
            times.push(t);
            lines.push(line);
            for (j, col) in cells.iter_mut().enumerate() {
                col.push(record.get(j + 1).unwrap_or("").to_string());
            }
        }
        if times.is_empty() {
            return Err(MasterError::Csv("the input table has no rows".into()));
        }
        Ok(InputTable {
            names,
            times,
            cells,
            lines,
            origin: String::new(),
        })
    }

    /// Binds every column to the input variable of its name and parses its cells by the
    /// variable's type ([`Value::parse`]); errors name the line and column.
    fn bind(
        &self,
        md: &ModelDescription,
        interpolation: Interpolation,
    ) -> Result<Vec<Signal>, MasterError> {
        let mut signals = Vec::with_capacity(self.names.len());
        for (j, name) in self.names.iter().enumerate() {
            let v = md.variable(name).ok_or_else(|| {
                MasterError::InvalidArgument(format!(
                    "input column {name:?} names no variable of the FMU"
                ))
            })?;
            if v.causality != Causality::Input {
                return Err(MasterError::InvalidArgument(format!(
                    "input column {name:?} is a variable of causality {:?}, not an input",
                    v.causality
                )));
            }
            let kind = v.exchange_type()?;
            let mut values = Vec::with_capacity(self.times.len());
            for (cell, line) in self.cells[j].iter().zip(&self.lines) {
                values.push(Value::parse(kind, cell).map_err(|e| {
                    MasterError::Csv(format!(
                        "{}line {line}, column {} ({name:?}): {e}",
                        self.origin,
                        j + 2
                    ))
                })?);
            }
            let linear = kind == VariableType::Real
                && v.variability == Variability::Continuous
                && interpolation == Interpolation::Linear;
            signals.push(Signal {
                vr: v.value_reference,
                kind,
                values,
                linear,
            });
        }
        Ok(signals)
    }
}

/// One bound input column: its variable, its values (of the variable's type) and whether it
/// is interpolated linearly.
struct Signal {
    vr: u32,
    kind: VariableType,
    values: Vec<Value>,
    linear: bool,
}

/// The last row with time ≤ t (the first row before the table) and the weight of the next
/// row at t (0 outside the table).
fn locate(times: &[f64], t: f64) -> (usize, f64) {
    let after = times.partition_point(|&ti| ti <= t);
    if after == 0 {
        return (0, 0.0);
    }
    let i = after - 1;
    if i + 1 == times.len() {
        return (i, 0.0);
    }
    (i, (t - times[i]) / (times[i + 1] - times[i]))
}

impl Signal {
    fn at(&self, times: &[f64], t: f64) -> Value {
        let (i, w) = locate(times, t);
        match (&self.values[i], self.values.get(i + 1)) {
            (Value::Real(a), Some(Value::Real(b))) if self.linear && w > 0.0 => {
                Value::Real(a + w * (b - a))
            }
            (held, _) => held.clone(),
        }
    }
}

/// What to run.
#[derive(Debug, Clone)]
pub struct CosimConfig {
    pub start_time: f64,
    pub stop_time: f64,
    pub step_size: f64,
    pub tolerance: Option<f64>,
    /// For continuous Real inputs only; every other input is held.
    pub interpolation: Interpolation,
    /// `name=value` texts, parsed by the variable's type ([`Value::parse`]); set before
    /// initialization.
    pub parameters: Vec<(String, String)>,
    /// Variables to record; empty = every output, in ModelVariables order.
    pub record: Vec<String>,
    pub instance: InstanceOptions,
}

impl CosimConfig {
    pub fn new(stop_time: f64, step_size: f64) -> Self {
        CosimConfig {
            start_time: 0.0,
            stop_time,
            step_size,
            tolerance: None,
            interpolation: Interpolation::Linear,
            parameters: Vec::new(),
            record: Vec::new(),
            instance: InstanceOptions::default(),
        }
    }
}

/// How a run ended (its rows went to the sink).
#[derive(Debug, Clone)]
pub struct CosimOutcome {
    /// Set when the FMU discarded a step without ending the simulation: the rows up to the
    /// last good communication point were delivered, and this says where and why.
    pub stopped: Option<String>,
    /// Set when the FMU ended the simulation itself (`fmi2Terminated`): the time of the
    /// last row.
    pub ended_by_fmu: Option<f64>,
    pub log: Vec<LogRecord>,
}

/// The recorded trajectory in memory (see [`CosimOutcome`] for `stopped` and
/// `ended_by_fmu`).
#[derive(Debug, Clone)]
pub struct CosimResult {
    pub names: Vec<String>,
    pub rows: Vec<(f64, Vec<Value>)>,
    pub stopped: Option<String>,
    pub ended_by_fmu: Option<f64>,
    pub log: Vec<LogRecord>,
}

impl RowSink for CosimResult {
    fn columns(&mut self, names: &[String]) -> Result<(), MasterError> {
        self.names = names.to_vec();
        Ok(())
    }

    fn row(&mut self, time: f64, values: &[Value]) -> Result<(), MasterError> {
        self.rows.push((time, values.to_vec()));
        Ok(())
    }
}

impl CosimResult {
    pub fn write_csv(&self, path: &Path) -> Result<(), MasterError> {
        let mut file = CsvFile::new(path);
        file.columns(&self.names)?;
        for (t, values) in &self.rows {
            file.row(*t, values)?;
        }
        file.finish()
    }

    /// The column of a recorded Real variable.
    pub fn real_column(&self, name: &str) -> Option<Vec<f64>> {
        let j = self.names.iter().position(|n| n == name)?;
        self.rows
            .iter()
            .map(|(_, v)| match v[j] {
                Value::Real(x) => Some(x),
                _ => None,
            })
            .collect()
    }
}

/// Runs the co-simulation described by `config` and collects the rows. `fmu` is an
/// [`AnyFmu`] or a reference to a [`Fmu`](super::Fmu) or [`Fmu3`](super::Fmu3).
pub fn run(
    fmu: impl Into<AnyFmu>,
    inputs: Option<&InputTable>,
    config: &CosimConfig,
) -> Result<CosimResult, MasterError> {
    let mut result = CosimResult {
        names: Vec::new(),
        rows: Vec::new(),
        stopped: None,
        ended_by_fmu: None,
        log: Vec::new(),
    };
    let outcome = run_to(fmu, inputs, config, &mut result)?;
    result.stopped = outcome.stopped;
    result.ended_by_fmu = outcome.ended_by_fmu;
    result.log = outcome.log;
    Ok(result)
}

/// Reads the recorded variables (value reference, type) into `row`.
fn read_row(
    instance: &AnyInstance,
    recorded: &[(u32, VariableType)],
    row: &mut Vec<Value>,
) -> Result<(), MasterError> {
    row.clear();
    for &(vr, kind) in recorded {
        row.push(instance.get_value_of(vr, kind)?);
    }
    Ok(())
}

/// Runs the co-simulation described by `config`, handing every row to `sink` as soon as it
/// is recorded. Everything that can be checked before the FMU is instantiated (the grid,
/// the input columns and cells, the recorded names) is checked before the sink sees
/// anything.
pub fn run_to(
    fmu: impl Into<AnyFmu>,
    inputs: Option<&InputTable>,
    config: &CosimConfig,
    sink: &mut dyn RowSink,
) -> Result<CosimOutcome, MasterError> {
    let fmu: AnyFmu = fmu.into();
    let grid = Grid::new(config.start_time, config.stop_time, config.step_size)?;
    let md = fmu.model_description();
    let cs = md
        .co_simulation
        .as_ref()
        .ok_or_else(|| MasterError::ModelDescription("not a Co-Simulation FMU".into()))?;
    grid.check_variable_steps(cs.can_handle_variable_communication_step_size, "the FMU")?;
    let signals = match inputs {
        Some(table) => table.bind(md, config.interpolation)?,
        None => Vec::new(),
    };
    let mut parameters = Vec::with_capacity(config.parameters.len());
    for (name, text) in &config.parameters {
        let v = md
            .variable(name)
            .ok_or_else(|| MasterError::UnknownVariable(name.clone()))?;
        let kind = v.exchange_type()?;
        let value = Value::parse(kind, text)
            .map_err(|e| MasterError::InvalidArgument(format!("--param {name}: {e}")))?;
        parameters.push((name, value));
    }
    // By default every output the master exchanges (an FMI 3.0 output of another type or
    // shape can only be left out).
    let names: Vec<String> = if config.record.is_empty() {
        md.variables_with(Causality::Output)
            .filter(|v| v.variable_type().is_some())
            .map(|v| v.name.clone())
            .collect()
    } else {
        config.record.clone()
    };
    let mut recorded = Vec::with_capacity(names.len());
    for name in &names {
        let v = md
            .variable(name)
            .ok_or_else(|| MasterError::UnknownVariable(name.clone()))?;
        recorded.push((v.value_reference, v.exchange_type()?));
    }

    let instance = fmu.instantiate(&md.model_name, config.instance)?;
    instance.setup_experiment(config.tolerance, config.start_time, Some(config.stop_time))?;
    for (name, value) in &parameters {
        instance.set_value(name, value)?;
    }
    instance.enter_initialization_mode()?;
    let times = inputs.map_or(&[][..], |t| &t.times[..]);
    let apply_inputs = |t: f64| -> Result<(), MasterError> {
        for s in &signals {
            instance.set_value_of(s.vr, s.kind, &s.at(times, t))?;
        }
        Ok(())
    };

    apply_inputs(grid.start)?;
    instance.exit_initialization_mode()?;
    sink.columns(&names)?;
    let mut row = Vec::with_capacity(recorded.len());
    read_row(&instance, &recorded, &mut row)?;
    sink.row(grid.start, &row)?;
    let mut stopped = None;
    let mut ended_by_fmu = None;
    for k in 0..grid.steps {
        let (t, h, t_next) = (grid.time(k), grid.step_size(k), grid.time(k + 1));
        apply_inputs(t)?;
        match instance.step(t, h)? {
            StepEnd::Done => {
                read_row(&instance, &recorded, &mut row)?;
                sink.row(t_next, &row)?;
            }
            StepEnd::Ended { at } => {
                let end = match at {
                    Some(a) if a > t => {
                        // The FMU's own time, unless it claims to be past the step's end.
                        let a = if a > t_next && !reached(at, t_next) {
                            t_next
                        } else {
                            a
                        };
                        read_row(&instance, &recorded, &mut row)?;
                        sink.row(a, &row)?;
                        a
                    }
                    _ => t,
                };
                ended_by_fmu = Some(end);
                break;
            }
            StepEnd::Discarded(why) => {
                stopped = Some(format!("{why}; stopped at t = {t}"));
                break;
            }
        }
    }
    if stopped.is_none() {
        instance.terminate()?;
    }
    Ok(CosimOutcome {
        stopped,
        ended_by_fmu,
        log: instance.take_log(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(text: &str) -> InputTable {
        InputTable::from_csv_reader(text.as_bytes()).unwrap()
    }

    const MD: &str = r#"<fmiModelDescription fmiVersion="2.0" modelName="M" guid="g">
        <CoSimulation modelIdentifier="M"/>
        <ModelVariables>
        <ScalarVariable name="a" valueReference="0" causality="input"><Real/></ScalarVariable>
        <ScalarVariable name="d" valueReference="1" causality="input" variability="discrete"><Real/></ScalarVariable>
        <ScalarVariable name="n" valueReference="2" causality="input" variability="discrete"><Integer/></ScalarVariable>
        <ScalarVariable name="s" valueReference="3" causality="input" variability="discrete"><String/></ScalarVariable>
        <ScalarVariable name="p" valueReference="4" causality="parameter" variability="fixed"><Real start="1"/></ScalarVariable>
        </ModelVariables></fmiModelDescription>"#;

    fn md() -> ModelDescription {
        ModelDescription::parse(MD).unwrap()
    }

    /// Column `name` of `text` bound to [`MD`], sampled at `ts`.
    fn sampled(text: &str, interpolation: Interpolation, ts: &[f64]) -> Vec<Value> {
        let t = table(text);
        let signals = t.bind(&md(), interpolation).unwrap();
        ts.iter().map(|&x| signals[0].at(&t.times, x)).collect()
    }

    fn reals(xs: &[f64]) -> Vec<Value> {
        xs.iter().map(|&x| Value::Real(x)).collect()
    }

    #[test]
    fn continuous_reals_are_linear_or_held_and_discrete_ones_held() {
        let ts = [0.5, 1.0, 2.0, 2.9];
        let text = "time,a\n0,0\n1,10\n3,30\n";
        assert_eq!(
            sampled(text, Interpolation::Linear, &ts),
            reals(&[5.0, 10.0, 20.0, 29.0])
        );
        assert_eq!(
            sampled(text, Interpolation::ZeroOrderHold, &ts),
            reals(&[0.0, 10.0, 10.0, 10.0])
        );
        let text = "time,d\n0,0\n1,10\n3,30\n";
        assert_eq!(
            sampled(text, Interpolation::Linear, &ts),
            reals(&[0.0, 10.0, 10.0, 10.0])
        );
    }

    #[test]
    fn holds_outside_the_table() {
        assert_eq!(
            sampled("time,a\n1,10\n2,20\n", Interpolation::Linear, &[-5.0, 9.0]),
            reals(&[10.0, 20.0])
        );
    }

    #[test]
    fn the_later_of_two_rows_at_one_time_wins() {
        assert_eq!(
            sampled(
                "time,a\n0,0\n1,0\n1,5\n2,5\n",
                Interpolation::Linear,
                &[0.999, 1.0, 1.5]
            ),
            reals(&[0.0, 5.0, 5.0])
        );
    }

    #[test]
    fn integer_and_string_columns_keep_their_type() {
        assert_eq!(
            sampled("time,n\n0,1\n1,2.0\n", Interpolation::Linear, &[0.5, 1.0]),
            [Value::Integer(1), Value::Integer(2)]
        );
        assert_eq!(
            sampled(
                "time,s\n0, x \n1,\"y,z\"\n",
                Interpolation::Linear,
                &[0.5, 1.0]
            ),
            [Value::String(" x ".into()), Value::String("y,z".into())]
        );
    }

    #[test]
    fn rejects_bad_tables() {
        for bad in [
            "t,a\n0,1\n",
            "time,a\n",
            "time,a\n1,0\n0,1\n",
            "time,a\nnan,1\n",
            "time,a\nx,1\n",
            "time,a,a\n0,1,2\n",
            "time,time\n0,1\n",
            "time,a\n0,1,2\n",
        ] {
            assert!(
                InputTable::from_csv_reader(bad.as_bytes()).is_err(),
                "accepted {bad:?}"
            );
        }
    }

    #[test]
    fn rejects_cells_that_are_not_values_of_the_column_type_naming_line_and_column() {
        for (bad, says) in [
            (
                "time,a\n0,x\n",
                "line 2, column 2 (\"a\"): \"x\" is not a Real",
            ),
            (
                "time,a\n0,1\n1,nan\n",
                "line 3, column 2 (\"a\"): \"nan\" is not a finite",
            ),
            ("time,a\n0,inf\n", "not a finite"),
            (
                "time,n\n0,1.7\n",
                "line 2, column 2 (\"n\"): \"1.7\" is not an integer",
            ),
            ("time,n\n0,3e10\n", "outside the Integer range"),
            ("time,a,n\n0,1,-1e10\n", "column 3"),
            ("time,nope\n0,1\n", "names no variable"),
            ("time,p\n0,1\n", "not an input"),
        ] {
            let e = table(bad)
                .bind(&md(), Interpolation::Linear)
                .err()
                .unwrap_or_else(|| panic!("accepted {bad:?}"))
                .to_string();
            assert!(e.contains(says), "{bad:?}: {e}");
        }
    }
}
