//! `snakec sweep ... -o OUT.parquet`: the sweep's rows as Apache Parquet, one typed
//! column per CSV column.
//!
//! Every column is Float64 (a field varied over words is Utf8): the varied fields
//! (never null) in SI, then the metrics, where a value the CSV leaves empty (no value,
//! or not finite) is null. Each numeric field's metadata has its `unit`; the file's metadata has the design's name, the `--vary`
//! texts, the metrics, the shard and the snakec version. Chunks arrive from
//! [`Plan::run_columns`] in row order and are encoded as they come, so a row group
//! (about a million rows) is the most that is held in memory. Pages are plain and
//! uncompressed: the encoder runs on one thread beside the model, and a codec would
//! take it longer per row than the model takes (docs/sweep.md has the sizes).

use arrow_array::{ArrayRef, Float64Array, RecordBatch, StringArray};
use arrow_schema::{DataType, Field, Schema, SchemaRef};
use parquet::arrow::ArrowWriter;
use parquet::basic::Compression;
use parquet::file::properties::{EnabledStatistics, WriterProperties};
use snakec_core::model::sweep::{Plan, Table, METRICS};
use std::collections::HashMap;
use std::io::Write;
use std::sync::Arc;

/// Rows per row group: large enough for fast scans, small enough to hold in memory.
const ROW_GROUP: usize = 1 << 20;

/// The Arrow schema of a sweep's Parquet file.
pub fn schema(plan: &Plan, shard: (u64, u64)) -> Schema {
    let unit = |u: String| HashMap::from([("unit".to_string(), u)]);
    let mut fields: Vec<Field> = plan
        .axes
        .iter()
        .map(|a| match a.words.is_empty() {
            true => Field::new(a.path.as_str(), DataType::Float64, false).with_metadata(unit(a.si_unit())),
            false => Field::new(a.path.as_str(), DataType::Utf8, false),
        })
        .collect();
    for &m in &plan.metrics {
        let u = METRICS.iter().find(|row| row.0 == m).map_or("", |row| row.2);
        fields.push(Field::new(m.name(), DataType::Float64, true).with_metadata(unit(u.to_string())));
    }
    let vary: Vec<&str> = plan.axes.iter().map(|a| a.text.as_str()).collect();
    let metrics: Vec<&str> = plan.metrics.iter().map(|m| m.name()).collect();
    let meta = HashMap::from([
        ("snakec.design".to_string(), plan.base.name.clone()),
        ("snakec.vary".to_string(), serde_json::to_string(&vary).unwrap_or_default()),
        ("snakec.metrics".to_string(), serde_json::to_string(&metrics).unwrap_or_default()),
        ("snakec.shard".to_string(), format!("{}/{}", shard.0, shard.1)),
        ("snakec.version".to_string(), env!("CARGO_PKG_VERSION").to_string()),
    ]);
    Schema::new_with_metadata(fields, meta)
}

/// Bytes per valid row, for the size a run states before it starts: 8 per column.
pub fn bytes_per_row(plan: &Plan) -> f64 {
    8.0 * (plan.axes.len() + plan.metrics.len()) as f64
}

/// A Parquet file being written, a chunk of rows at a time.
pub struct ParquetOut<W: Write + Send> {
    writer: ArrowWriter<W>,
    schema: SchemaRef,
    axes: usize,
    /// The words of each axis varied over words (empty for a numeric axis).
    words: Vec<Vec<&'static str>>,
}

fn io(e: parquet::errors::ParquetError) -> std::io::Error {
    std::io::Error::other(e)
}

impl<W: Write + Send> ParquetOut<W> {
    pub fn new(out: W, plan: &Plan, shard: (u64, u64)) -> std::io::Result<Self> {
        let schema = Arc::new(schema(plan, shard));
        let props = WriterProperties::builder()
            .set_compression(Compression::UNCOMPRESSED)
            // A dictionary would shrink the grid columns, but hashing every value costs
            // more than the model.
            .set_dictionary_enabled(false)
            .set_statistics_enabled(EnabledStatistics::Chunk)
            .set_max_row_group_row_count(Some(ROW_GROUP))
            .set_created_by(format!("snakec {}", env!("CARGO_PKG_VERSION")))
            .build();
        let writer = ArrowWriter::try_new(out, schema.clone(), Some(props)).map_err(io)?;
        let words = plan.axes.iter().map(|a| a.words.clone()).collect();
        Ok(ParquetOut { writer, schema, axes: plan.axes.len(), words })
    }

    /// Encodes one chunk's rows; takes its columns.
    pub fn write(&mut self, t: &mut Table) -> std::io::Result<()> {
        if t.columns.first().is_none_or(|c| c.is_empty()) {
            return Ok(());
        }
        let columns: Vec<ArrayRef> = t
            .columns
            .iter_mut()
            .enumerate()
            .map(|(k, c)| {
                let values = std::mem::take(c);
                // A word axis comes as indices into its words.
                if let Some(words) = self.words.get(k).filter(|w| !w.is_empty()) {
                    return Arc::new(StringArray::from_iter_values(values.iter().map(|&i| words[i as usize])))
                        as ArrayRef;
                }
                // A metric the CSV leaves empty is null here.
                let nulls = (k >= self.axes && values.iter().any(|x| !x.is_finite()))
                    .then(|| values.iter().map(|x| x.is_finite()).collect::<arrow_buffer::NullBuffer>());
                Arc::new(Float64Array::new(values.into(), nulls)) as ArrayRef
            })
            .collect();
        let batch = RecordBatch::try_new(self.schema.clone(), columns).map_err(std::io::Error::other)?;
        self.writer.write(&batch).map_err(io)
    }

    /// Writes the last row group and the footer, and returns the output.
    pub fn finish(self) -> std::io::Result<W> {
        self.writer.into_inner().map_err(io)
    }
}
