//! Where the recorded rows go: a [`RowSink`] receives the column names once and then every
//! row as it is produced, so a run never has to hold its trajectory in memory. [`CsvRows`]
//! writes them as CSV; the in-memory results (`CosimResult`, `SystemResult`) are sinks too.

use super::{MasterError, Value};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Receives a run's output: `columns` once (the recorded variables, without `time`), then
/// `row` for every recorded communication point, in time order. An error from the sink ends
/// the run with that error.
pub trait RowSink {
    fn columns(&mut self, names: &[String]) -> Result<(), MasterError>;
    fn row(&mut self, time: f64, values: &[Value]) -> Result<(), MasterError>;
}

/// The CSV text of a value: Reals in Rust's shortest round-trip form (`{:?}`: `0.1`, `1.0`,
/// `1e-300`; the text parses back to the same bits), Integers, Int64s and Enumerations as integers,
/// Booleans as 0/1, Strings as they are (the CSV writer quotes them when needed).
pub fn csv_text(value: &Value) -> String {
    match value {
        Value::Real(x) => format!("{x:?}"),
        Value::Integer(i) => i.to_string(),
        Value::Int64(i) => i.to_string(),
        Value::Boolean(b) => (*b as i32).to_string(),
        Value::String(s) => s.clone(),
    }
}

/// Writes rows as CSV (RFC 4180 quoting: a field with a comma, quote or line break is
/// quoted, quotes doubled): the header `time,<names>`, then one line per row.
pub struct CsvRows<W: Write> {
    out: csv::Writer<W>,
    record: Vec<String>,
}

fn csv_error(e: csv::Error) -> MasterError {
    MasterError::Csv(e.to_string())
}

impl<W: Write> CsvRows<W> {
    pub fn new(w: W) -> Self {
        CsvRows {
            out: csv::Writer::from_writer(w),
            record: Vec::new(),
        }
    }

    /// Flushes what is buffered.
    pub fn flush(&mut self) -> Result<(), MasterError> {
        self.out
            .flush()
            .map_err(|e| MasterError::Csv(e.to_string()))
    }
}

impl<W: Write> RowSink for CsvRows<W> {
    fn columns(&mut self, names: &[String]) -> Result<(), MasterError> {
        self.out
            .write_record(std::iter::once("time").chain(names.iter().map(String::as_str)))
            .map_err(csv_error)
    }

    fn row(&mut self, time: f64, values: &[Value]) -> Result<(), MasterError> {
        self.record.clear();
        self.record.push(format!("{time:?}"));
        self.record.extend(values.iter().map(csv_text));
        self.out.write_record(&self.record).map_err(csv_error)
    }
}

/// A CSV file, created when the columns arrive (so a run refused before it starts leaves no
/// file) and written through a buffer; [`CsvFile::finish`] flushes it. Errors name the path.
pub struct CsvFile {
    path: PathBuf,
    rows: Option<CsvRows<std::io::BufWriter<std::fs::File>>>,
}

impl CsvFile {
    pub fn new(path: &Path) -> Self {
        CsvFile {
            path: path.to_path_buf(),
            rows: None,
        }
    }

    fn named(&self, e: MasterError) -> MasterError {
        match e {
            MasterError::Csv(m) => MasterError::Csv(format!("{}: {m}", self.path.display())),
            other => other,
        }
    }

    /// Flushes the file (if it was created).
    pub fn finish(&mut self) -> Result<(), MasterError> {
        match self.rows.as_mut().map(CsvRows::flush) {
            Some(Err(e)) => Err(self.named(e)),
            _ => Ok(()),
        }
    }
}

impl RowSink for CsvFile {
    fn columns(&mut self, names: &[String]) -> Result<(), MasterError> {
        let file = std::fs::File::create(&self.path).map_err(|source| MasterError::Io {
            path: self.path.display().to_string(),
            source,
        })?;
        let rows = self
            .rows
            .insert(CsvRows::new(std::io::BufWriter::new(file)));
        let r = rows.columns(names);
        r.map_err(|e| self.named(e))
    }

    fn row(&mut self, time: f64, values: &[Value]) -> Result<(), MasterError> {
        let Some(rows) = self.rows.as_mut() else {
            return Err(MasterError::Csv(format!(
                "{}: a row before the columns",
                self.path.display()
            )));
        };
        let r = rows.row(time, values);
        r.map_err(|e| self.named(e))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_are_written_with_round_trip_reals_and_quoted_text() {
        let mut buf = Vec::new();
        {
            let mut w = CsvRows::new(&mut buf);
            w.columns(&["x".into(), "n".into(), "b".into(), "s".into()])
                .unwrap();
            w.row(
                0.1,
                &[
                    Value::Real(1e-300),
                    Value::Integer(-3),
                    Value::Boolean(true),
                    Value::String("a, \"b\"".into()),
                ],
            )
            .unwrap();
            w.row(
                1.0,
                &[
                    Value::Real(2.0),
                    Value::Integer(0),
                    Value::Boolean(false),
                    Value::String("plain".into()),
                ],
            )
            .unwrap();
            w.flush().unwrap();
        }
        assert_eq!(
            String::from_utf8(buf).unwrap(),
            "time,x,n,b,s\n0.1,1e-300,-3,1,\"a, \"\"b\"\"\"\n1.0,2.0,0,0,plain\n"
        );
    }

    #[test]
    fn a_csv_file_is_created_only_when_the_columns_arrive() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("out.csv");
        let mut f = CsvFile::new(&path);
        f.finish().unwrap();
        assert!(!path.exists());
        f.columns(&["y".into()]).unwrap();
        f.row(0.0, &[Value::Real(1.5)]).unwrap();
        f.finish().unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "time,y\n0.0,1.5\n");
    }
}
