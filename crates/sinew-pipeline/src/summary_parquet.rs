//! Parquet output of the study [`Summary`] (feature `parquet`, on by default).
//!
//! The table is the one written as `summary.csv`: the text columns `job`,
//! `trial`, `condition`, `status` and `error` become non-null UTF-8 columns;
//! every other column (`seconds` and the summary numbers such as
//! `id_peak_abs_<coord>` or `so_rms_force_n_<muscle>`) becomes a nullable
//! Float64 column, null where the CSV cell is empty (e.g. a failed job).
//! One row group, Snappy compression. Written with the arrow-rs `parquet`
//! crate; readable by pyarrow, polars, DuckDB, pandas.

use std::path::Path;
use std::sync::Arc;

use arrow_array::{ArrayRef, Float64Array, RecordBatch, StringArray};
use arrow_schema::{DataType, Field, Schema};
use parquet::arrow::ArrowWriter;
use parquet::basic::Compression;
use parquet::file::properties::WriterProperties;

use crate::PipelineError;
use crate::summary::Summary;

/// Columns kept as text; all others are numeric.
pub const TEXT_COLUMNS: [&str; 5] = ["job", "trial", "condition", "status", "error"];

fn out_err(file: &Path, msg: impl std::fmt::Display) -> PipelineError {
    PipelineError::Output { file: file.to_path_buf(), msg: msg.to_string() }
}

/// Build the Arrow record batch of a summary. `file` only names the
/// destination in errors (a numeric cell that does not parse as a number).
pub fn to_record_batch(summary: &Summary, file: &Path) -> Result<RecordBatch, PipelineError> {
    let mut fields = Vec::with_capacity(summary.header.len());
    let mut columns: Vec<ArrayRef> = Vec::with_capacity(summary.header.len());
    for (j, name) in summary.header.iter().enumerate() {
        let cell = |r: &Vec<String>| r.get(j).cloned().unwrap_or_default();
        if TEXT_COLUMNS.contains(&name.as_str()) {
            fields.push(Field::new(name, DataType::Utf8, false));
            columns.push(Arc::new(StringArray::from(summary.rows.iter().map(cell).collect::<Vec<_>>())));
        } else {
            let mut vals = Vec::with_capacity(summary.rows.len());
            for (i, r) in summary.rows.iter().enumerate() {
                let s = cell(r);
                let s = s.trim();
                if s.is_empty() {
                    vals.push(None);
                } else {
                    let v: f64 = s.parse().map_err(|_| {
                        out_err(file, format!("row {} (job '{}'), column '{name}': '{s}' is not a number", i + 1, r.first().map(String::as_str).unwrap_or("")))
                    })?;
                    vals.push(Some(v));
                }
            }
            fields.push(Field::new(name, DataType::Float64, true));
            columns.push(Arc::new(Float64Array::from(vals)));
        }
    }
    RecordBatch::try_new(Arc::new(Schema::new(fields)), columns).map_err(|e| out_err(file, e))
}

/// Encode a summary as Parquet file bytes.
pub fn to_parquet_bytes(summary: &Summary, file: &Path) -> Result<Vec<u8>, PipelineError> {
    let batch = to_record_batch(summary, file)?;
    let props = WriterProperties::builder().set_compression(Compression::SNAPPY).build();
    let mut buf = Vec::new();
    let mut w = ArrowWriter::try_new(&mut buf, batch.schema(), Some(props)).map_err(|e| out_err(file, e))?;
    w.write(&batch).map_err(|e| out_err(file, e))?;
    w.close().map_err(|e| out_err(file, e))?;
    Ok(buf)
}

/// Write `summary` to `path` as Parquet, whole or not at all (temporary
/// file + rename, via [`sinew_io::write_atomic`]).
pub fn write_parquet(summary: &Summary, path: &Path) -> Result<(), PipelineError> {
    let bytes = to_parquet_bytes(summary, path)?;
    sinew_io::write_atomic(path, &bytes).map_err(|e| out_err(path, e))
}

#[cfg(test)]
mod tests {
    use super::*;
    use arrow_array::Array;
    use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;

    fn s(v: &[&str]) -> Vec<String> {
        v.iter().map(|x| x.to_string()).collect()
    }

    #[test]
    fn parquet_round_trip_with_nulls_and_text() {
        let summary = Summary {
            header: s(&["job", "trial", "condition", "status", "seconds", "error", "id_peak_abs_hip_flexion_r", "so_rms_force_n_soleus_r"]),
            rows: vec![
                s(&["walk/loaded", "walk", "loaded", "ok", "1.250", "", "87.125", "1234.5e-1"]),
                s(&["bad", "bad", "", "failed", "", "bad.trc: line 7: expected 3 numbers, \"x\"", "", ""]),
                s(&["arm", "arm", "", "ok (resumed)", "0.5", "", "-3.0e-7", ""]),
            ],
        };
        let dir = std::env::temp_dir().join(format!("sinew_pq_{}", std::process::id()));
        let path = dir.join("summary.parquet");
        write_parquet(&summary, &path).unwrap();
        // No temporary file is left beside the result.
        let left: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert_eq!(left, vec![std::ffi::OsString::from("summary.parquet")]);

        let file = std::fs::File::open(&path).unwrap();
        let reader = ParquetRecordBatchReaderBuilder::try_new(file).unwrap().build().unwrap();
        let batches: Vec<RecordBatch> = reader.map(|b| b.unwrap()).collect();
        assert_eq!(batches.len(), 1);
        let b = &batches[0];
        assert_eq!(b.num_rows(), 3);
        let names: Vec<String> = b.schema().fields().iter().map(|f| f.name().clone()).collect();
        assert_eq!(names, summary.header);
        for (j, name) in summary.header.iter().enumerate() {
            let col = b.column(j);
            if TEXT_COLUMNS.contains(&name.as_str()) {
                assert_eq!(col.data_type(), &DataType::Utf8, "{name}");
                let a = col.as_any().downcast_ref::<StringArray>().unwrap();
                for (i, r) in summary.rows.iter().enumerate() {
                    assert_eq!(a.value(i), r[j]);
                }
            } else {
                assert_eq!(col.data_type(), &DataType::Float64, "{name}");
                let a = col.as_any().downcast_ref::<Float64Array>().unwrap();
                for (i, r) in summary.rows.iter().enumerate() {
                    if r[j].is_empty() {
                        assert!(a.is_null(i), "{name} row {i} should be null");
                    } else {
                        assert_eq!(a.value(i), r[j].parse::<f64>().unwrap(), "{name} row {i}");
                    }
                }
            }
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn non_numeric_cell_is_a_clear_error() {
        let summary =
            Summary { header: s(&["job", "trial", "condition", "status", "seconds", "error", "x"]), rows: vec![s(&["j1", "t", "", "ok", "1", "", "abc"])] };
        let e = to_parquet_bytes(&summary, Path::new("out/summary.parquet")).unwrap_err().to_string();
        assert!(e.contains("out/summary.parquet") && e.contains("'x'") && e.contains("abc") && e.contains("j1"), "{e}");
    }
}
