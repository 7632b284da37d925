//! `snakec sweep ... -o OUT.parquet`: the sweep's rows as Apache Parquet, one typed
//! column per CSV column.
//!
//! Every column is Float64 (a field varied over words is Utf8): the varied fields
//! (never null) in SI, then the metrics, where a value the CSV leaves empty (no value,
//! or not finite) is null. Each numeric field's metadata has its `unit`; the file's
//! metadata has the design's name, the `--vary` texts, the metrics, the shard and the
//! snakec version.
//!
//! The pages are encoded here rather than by arrow-rs's column writers, because the
//! grid is known: a varied field's value at a grid row is its axis's value at the row's
//! index, so its column is the dictionary of the axis's values in the row group and
//! the indices, run-length encoded where they repeat (the outer axes) and bit-packed
//! where they count (the innermost), without hashing a value. Metrics are plain pages.
//! A row group holds the valid rows of 2²⁰ grid points; chunks arrive from
//! [`Plan::run_columns`] in row order and are encoded as they come, and a finished row
//! group is written while the next one fills, so two row groups are the most that is
//! held in memory. The parquet crate serializes the page headers, builds the metadata
//! and writes the footer.

use arrow_schema::{DataType, Field, Schema};
use bytes::Bytes;
use parquet::arrow::{add_encoded_arrow_schema_to_metadata, ArrowSchemaConverter};
use parquet::basic::{Compression, Encoding, PageType};
use parquet::column::page::{CompressedPage, Page as PageData, PageWriter};
use parquet::data_type::ByteArray;
use parquet::file::metadata::{
    ColumnChunkMetaData, FileMetaData, PageEncodingStats, ParquetMetaData, ParquetMetaDataWriter, RowGroupMetaData,
};
use parquet::file::properties::{WriterProperties, WriterPropertiesPtr};
use parquet::file::statistics::{Statistics, ValueStatistics};
use parquet::file::writer::{SerializedPageWriter, TrackedWrite};
use parquet::schema::types::SchemaDescPtr;
use snakec_core::model::sweep::{Axis, Plan, Table, METRICS};
use std::collections::HashMap;
use std::io::{IoSlice, Write};
use std::sync::Arc;

/// Grid points per row group: large enough for fast scans, small enough to hold in
/// memory.
const ROW_GROUP: u64 = 1 << 20;

/// Rows per data page (1 MB of a Float64 column).
const PAGE_ROWS: usize = 1 << 17;

/// Most values a varied field's dictionary may have; beyond it the column is plain.
/// The indices' bit width is then at most 16.
const DICT_MAX: u64 = 1 << 16;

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

/// Bytes per valid row, for the size a run states before it starts: 8 per metric and
/// per plain varied field, the bit width of its indices for a varied field with a
/// dictionary (next to nothing for one that changes only every few rows).
pub fn bytes_per_row(plan: &Plan) -> f64 {
    let mut stride = 1u64;
    let mut bytes = 8.0 * plan.metrics.len() as f64;
    for a in plan.axes.iter().rev() {
        let values = (a.count as u64).min(ROW_GROUP / stride + 1);
        let dict = !a.words.is_empty() || (values <= DICT_MAX && values * 4 <= ROW_GROUP);
        bytes += match (dict, stride) {
            (false, _) => 8.0,
            (true, s) if s < 8 => bit_width(values) as f64 / 8.0,
            (true, _) => 0.0,
        };
        stride = stride.saturating_mul(a.count as u64);
    }
    bytes
}

fn io(e: parquet::errors::ParquetError) -> std::io::Error {
    std::io::Error::other(e)
}

/// A Parquet file being written, a chunk of rows at a time. The pages are kept as they
/// come, each column's in a list, and a finished row group's pages go to the output
/// from where they are, a few at each of the chunks that follow: no copy into a column
/// chunk buffer, and none through `append_column`'s 8 kB reads. The crate makes the
/// headers, the metadata and the footer.
pub struct ParquetOut<W: Write + Send> {
    out: W,
    /// Bytes written so far: where the next column chunk starts in the file.
    at: u64,
    descr: SchemaDescPtr,
    props: WriterPropertiesPtr,
    row_groups: Vec<RowGroupMetaData>,
    layout: Arc<Layout>,
    group: Option<Group>,
    heads: Heads,
    /// The last dictionary page of each varied field, with its range of indices: the
    /// next row group usually has the same one.
    dicts: Vec<Option<Dict>>,
    /// Written metric columns, back in the tables as they empty ([`ParquetOut::write`]).
    spare_floats: Vec<Vec<f64>>,
    /// Written page buffers, back to the workers through their [`Prepared`].
    spare_bytes: Vec<Vec<u8>>,
    /// Headers and small pages, copied together until a large page or the footer.
    stage: Vec<u8>,
    /// The last finished row group's pages not written yet, in file order.
    pending: std::collections::VecDeque<Page>,
    /// Pending pages written at each chunk.
    quota: usize,
}

/// A varied field's dictionary page: the range of indices it holds, its header and
/// its values.
#[derive(Clone)]
struct Dict {
    range: (u64, u64),
    head: Vec<u8>,
    values: Bytes,
}

/// What the encoding needs of the sweep: its axes and where its rows lie.
struct Layout {
    axes: Vec<Axis>,
    /// Grid rows between consecutive indices of each axis.
    strides: Vec<u64>,
    metrics: usize,
    range: std::ops::Range<u64>,
}

/// Encodes chunks into pages on the worker threads ([`Plan::run_columns`]'s `prepare`).
pub struct Encoder(Arc<Layout>);

/// One chunk's pages, encoded by an [`Encoder`] (none when the chunk was too small for
/// a page of its own, and [`ParquetOut::write`] encodes it with its neighbours).
#[derive(Default)]
pub struct Prepared {
    rows: usize,
    pages: Vec<Page>,
    /// The pages' columns, for their statistics.
    columns: Vec<Kind>,
    /// Buffers the writer gave back, for the next pages.
    spare: Vec<Vec<u8>>,
    error: Option<std::io::Error>,
}

/// Fewest rows a chunk has for its own pages.
const PREPARED_MIN: usize = 1024;

/// Page buffers a [`Prepared`] keeps for its next chunk.
const SPARE_PER_SLOT: usize = 4;

/// One page as the file holds it: the crate's header (with, for a metric, the
/// definition levels that open the page's data), then the rest of its data.
struct Page {
    head: Vec<u8>,
    body: Body,
}

enum Body {
    Bytes(Vec<u8>),
    /// A metric's values, the chunk's table column itself (Parquet's plain Float64 is
    /// the values' little-endian bytes).
    Floats(Vec<f64>),
    /// Metric `k`'s column of the chunk's table, which the writer takes.
    Table(usize),
    /// A dictionary page's values, shared by the row groups that have the same one.
    Shared(Bytes),
}

impl Page {
    fn len(&self) -> usize {
        self.head.len() + self.body.bytes().len()
    }
}

impl Body {
    fn bytes(&self) -> &[u8] {
        match self {
            Body::Bytes(b) => b,
            Body::Floats(v) => bytemuck::cast_slice(v),
            Body::Table(_) => &[],
            Body::Shared(b) => b,
        }
    }
}

/// The row group being encoded.
struct Group {
    /// Its grid rows.
    end: u64,
    rows: usize,
    /// Rows in the current page.
    page_rows: usize,
    columns: Vec<Column>,
}

/// One column chunk being encoded: its pages so far.
struct Column {
    pages: Vec<Page>,
    /// Whether the first page is the dictionary.
    dict: bool,
    data_pages: i32,
    kind: Kind,
}

enum Kind {
    /// A varied field, as indices into its dictionary (`Some((lo, hi))`: the axis's
    /// values at indices `lo..=hi`), or plain
    /// values; with the range of indices its rows have.
    Grid { axis: usize, dict: Option<(u64, u64)>, indices: Hybrid, plain: Vec<u8>, lo: u64, hi: u64, seen: Vec<bool> },
    /// Metric `index`: definition levels, the values that are not null, and their range.
    Metric { index: usize, levels: Hybrid, values: Vec<u8>, nulls: u64, min: f64, max: f64 },
}

impl<W: Write + Send> ParquetOut<W> {
    pub fn new(out: W, plan: &Plan, shard: (u64, u64), range: std::ops::Range<u64>) -> std::io::Result<Self> {
        let schema = schema(plan, shard);
        let mut props = WriterProperties::builder()
            .set_compression(Compression::UNCOMPRESSED)
            .set_created_by(format!("snakec {}", env!("CARGO_PKG_VERSION")))
            .build();
        add_encoded_arrow_schema_to_metadata(&schema, &mut props);
        let descr = ArrowSchemaConverter::new().convert(&schema).map_err(io)?;
        let mut strides = vec![1u64; plan.axes.len()];
        for k in (0..plan.axes.len().saturating_sub(1)).rev() {
            strides[k] = strides[k + 1] * plan.axes[k + 1].count as u64;
        }
        let layout = Layout { axes: plan.axes.clone(), strides, metrics: plan.metrics.len(), range };
        // The file's magic number; the footer ends with it too.
        let mut stage = Vec::with_capacity(STAGE + DIRECT);
        stage.extend_from_slice(b"PAR1");
        Ok(ParquetOut {
            out,
            at: 4,
            descr: Arc::new(descr),
            props: Arc::new(props),
            row_groups: Vec::new(),
            dicts: vec![None; plan.axes.len()],
            layout: Arc::new(layout),
            group: None,
            heads: Heads::new(),
            spare_floats: Vec::new(),
            spare_bytes: Vec::new(),
            stage,
            pending: Default::default(),
            quota: 0,
        })
    }

    /// The encoder for the worker threads.
    pub fn encoder(&self) -> Encoder {
        Encoder(self.layout.clone())
    }

    /// Writes one chunk's rows (`t.runs` names their grid rows; the varied fields'
    /// columns may be empty): its prepared pages, or else its rows into the pages
    /// being encoded.
    pub fn write(&mut self, t: &mut Table, prepared: &mut Prepared) -> std::io::Result<()> {
        if let Some(e) = prepared.error.take() {
            return Err(e);
        }
        self.drain(self.quota)?;
        while prepared.spare.len() < SPARE_PER_SLOT {
            let Some(b) = self.spare_bytes.pop() else { break };
            prepared.spare.push(b);
        }
        if prepared.rows > 0 {
            let row = t.runs[0].0;
            self.enter_group(row)?;
            let Some(g) = self.group.as_mut() else { unreachable!("a row group was started") };
            if g.page_rows > 0 {
                g.flush_page(&mut self.heads)?;
            }
            let na = self.layout.axes.len();
            for ((col, mut page), kind) in g.columns.iter_mut().zip(prepared.pages.drain(..)).zip(&prepared.columns) {
                if let Body::Table(k) = page.body {
                    // The table's column is the page's values: take it, and leave an
                    // emptied one of the same size for the table's next chunk.
                    let spare = self.spare_floats.pop().unwrap_or_default();
                    page.body = Body::Floats(std::mem::replace(&mut t.columns[na + k], spare));
                }
                col.push_data(page);
                col.kind.merge(kind);
            }
            g.rows += prepared.rows;
            prepared.rows = 0;
            return Ok(());
        }
        let metrics = &t.columns[self.layout.axes.len()..];
        let mut pos = 0usize;
        for &(first, count) in &t.runs {
            let (mut row, end) = (first, first + count as u64);
            while row < end {
                self.enter_group(row)?;
                let Some(g) = self.group.as_mut() else { unreachable!("a row group was started") };
                let m = (end - row).min(g.end - row).min((PAGE_ROWS - g.page_rows) as u64) as usize;
                for col in g.columns.iter_mut() {
                    col.kind.append(&self.layout, row, m, metrics, pos);
                }
                g.rows += m;
                g.page_rows += m;
                pos += m;
                row += m as u64;
                if g.page_rows == PAGE_ROWS {
                    g.flush_page(&mut self.heads)?;
                }
            }
        }
        Ok(())
    }

    /// Makes the row group of grid row `row` the current one.
    fn enter_group(&mut self, row: u64) -> std::io::Result<()> {
        if self.group.as_ref().is_none_or(|g| row >= g.end) {
            self.finish_group()?;
            self.start_group(row)?;
        }
        Ok(())
    }

    /// Starts the row group of grid row `row`, with the dictionary pages.
    fn start_group(&mut self, row: u64) -> std::io::Result<()> {
        let (g0, g1) = self.layout.group(row);
        let mut columns = Vec::new();
        for kind in self.layout.columns(g0, g1, PAGE_ROWS) {
            let mut c = Column { pages: Vec::new(), dict: false, data_pages: 0, kind };
            if let Kind::Grid { axis, dict: Some(range), .. } = c.kind {
                let cached = self.dicts[axis].as_ref().filter(|d| d.range == range);
                let (head, values) = match cached {
                    Some(d) => (d.head.clone(), d.values.clone()),
                    None => {
                        let (values, count) = self.layout.dictionary(axis, range);
                        let head = self.heads.of(values.len(), |buf| PageData::DictionaryPage {
                            buf,
                            num_values: count,
                            encoding: Encoding::PLAIN,
                            is_sorted: false,
                        })?;
                        self.dicts[axis] = Some(Dict { range, head: head.clone(), values: values.clone() });
                        (head, values)
                    }
                };
                c.pages.push(Page { head, body: Body::Shared(values) });
                c.dict = true;
            }
            columns.push(c);
        }
        self.group = Some(Group { end: g1, rows: 0, page_rows: 0, columns });
        Ok(())
    }

    /// Writes the current row group, if it has rows: its pages, column by column, in
    /// vectored writes, and its metadata for the footer.
    fn finish_group(&mut self) -> std::io::Result<()> {
        let Some(mut g) = self.group.take() else { return Ok(()) };
        if g.rows == 0 {
            return Ok(());
        }
        if g.page_rows > 0 {
            g.flush_page(&mut self.heads)?;
        }
        let start = self.at;
        let mut at = start;
        let mut chunks = Vec::with_capacity(g.columns.len());
        for (c, col) in g.columns.iter().enumerate() {
            let descr = self.descr.column(c);
            let size: u64 = col.pages.iter().map(|p| p.len() as u64).sum();
            let data_at = at + if col.dict { col.pages[0].len() as u64 } else { 0 };
            chunks.push(col.metadata(descr, &self.layout.axes, g.rows as u64, at, data_at, size)?);
            at += size;
        }
        self.at = at;
        let group = RowGroupMetaData::builder(self.descr.clone())
            .set_column_metadata(chunks)
            .set_total_byte_size((at - start) as i64)
            .set_num_rows(g.rows as i64)
            .set_sorting_columns(self.props.sorting_columns().cloned())
            .set_ordinal(self.row_groups.len() as i32)
            .set_file_offset(start as i64)
            .build()
            .map_err(io)?;
        self.row_groups.push(group);
        // The previous row group's last pages go first; this one's are written a few at
        // each chunk that follows ([`Self::write`]), so that the writer's system time
        // spreads over the next row group's computing instead of stalling it.
        self.drain(usize::MAX)?;
        self.pending.extend(g.columns.into_iter().flat_map(|c| c.pages));
        // Over three quarters of the chunks of a row group.
        let chunks = self.pending.len() / self.descr.num_columns().max(1);
        self.quota = self.pending.len().div_ceil((chunks * 3 / 4).max(1));
        Ok(())
    }

    /// Writes up to `pages` of the pending pages, and gives their buffers back to the
    /// tables and the workers.
    fn drain(&mut self, pages: usize) -> std::io::Result<()> {
        for _ in 0..pages {
            let Some(page) = self.pending.pop_front() else { break };
            self.stage_or_write(&page)?;
            match page.body {
                Body::Floats(mut v) if self.spare_floats.len() < SPARE_FLOATS => {
                    v.clear();
                    self.spare_floats.push(v);
                }
                Body::Bytes(mut b) if self.spare_bytes.len() < SPARE_BYTES => {
                    b.clear();
                    self.spare_bytes.push(b);
                }
                _ => {}
            }
        }
        Ok(())
    }

    /// Writes a page: a large one with the staged bytes before it, in one call; a small
    /// one into the stage.
    fn stage_or_write(&mut self, page: &Page) -> std::io::Result<()> {
        let body = page.body.bytes();
        if body.len() >= DIRECT {
            write_all_vectored(&mut self.out, &[&self.stage, &page.head, body])?;
            self.stage.clear();
        } else {
            self.stage.extend_from_slice(&page.head);
            self.stage.extend_from_slice(body);
            if self.stage.len() >= STAGE {
                self.out.write_all(&self.stage)?;
                self.stage.clear();
            }
        }
        Ok(())
    }

    /// Writes the last row group and the footer, and returns the output.
    pub fn finish(mut self) -> std::io::Result<W> {
        self.finish_group()?;
        self.drain(usize::MAX)?;
        let props = &self.props;
        let rows = self.row_groups.iter().map(|g| g.num_rows()).sum();
        let file = FileMetaData::new(
            props.writer_version().as_num(),
            rows,
            Some(props.created_by().to_string()),
            props.key_value_metadata().cloned(),
            self.descr.clone(),
            None,
        );
        let meta = ParquetMetaData::new(file, std::mem::take(&mut self.row_groups));
        let mut footer = Vec::new();
        ParquetMetaDataWriter::new(&mut footer, &meta)
            .with_write_path_in_schema(props.write_path_in_schema())
            .with_preserve_page_index_locations(false)
            .finish()
            .map_err(io)?;
        self.stage.extend_from_slice(&footer);
        self.out.write_all(&self.stage)?;
        self.out.flush()?;
        Ok(self.out)
    }
}

/// Most written metric columns and page buffers kept for reuse: a row group's worth.
const SPARE_FLOATS: usize = 256;
const SPARE_BYTES: usize = 512;

/// Pages with fewer bytes of data than this are copied into the staging buffer; larger
/// ones go to the output from where they are.
const DIRECT: usize = 8 << 10;

/// Staged bytes that are written without waiting for a large page.
const STAGE: usize = 64 << 10;

/// Writes all of `pieces`, one after the other, in one system call where it can. A few
/// pieces a call: on Linux, one vectored write of a whole row group's pages (hundreds
/// of pieces) took three times the system time of the same bytes a page at a time.
fn write_all_vectored<W: Write>(out: &mut W, pieces: &[&[u8]]) -> std::io::Result<()> {
    let mut slices: Vec<IoSlice> = pieces.iter().map(|p| IoSlice::new(p)).collect();
    let mut left = &mut slices[..];
    IoSlice::advance_slices(&mut left, 0);
    while !left.is_empty() {
        match out.write_vectored(left) {
            Ok(0) => return Err(std::io::ErrorKind::WriteZero.into()),
            Ok(n) => IoSlice::advance_slices(&mut left, n),
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(e) => return Err(e),
        }
    }
    Ok(())
}

/// Page headers, serialized by the crate's [`SerializedPageWriter`] into a sink that
/// keeps only them: the page's data are shared zeros of its length, since a header
/// depends only on the sizes, counts and encodings.
struct Heads(TrackedWrite<HeadSink>);

/// Keeps the first [`HEAD_MAX`] bytes written to it of each page.
struct HeadSink(Vec<u8>);

/// Longest header this file's pages have (no statistics in pages: a few tens of bytes).
const HEAD_MAX: usize = 256;

impl Write for HeadSink {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let room = HEAD_MAX.saturating_sub(self.0.len());
        self.0.extend_from_slice(&buf[..room.min(buf.len())]);
        Ok(buf.len())
    }

    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

/// Zeros for [`Heads`]: as long as the largest page of fixed-width values.
fn zeros(len: usize) -> Bytes {
    static ZEROS: std::sync::OnceLock<Bytes> = std::sync::OnceLock::new();
    let z = ZEROS.get_or_init(|| Bytes::from(vec![0u8; 16 * PAGE_ROWS + DICT_MAX as usize * 8]));
    if len <= z.len() {
        z.slice(..len)
    } else {
        Bytes::from(vec![0u8; len])
    }
}

impl Heads {
    fn new() -> Heads {
        Heads(TrackedWrite::new(HeadSink(Vec::new())))
    }

    /// The header of the page that `page` makes of `len` bytes of data.
    fn of(&mut self, len: usize, page: impl FnOnce(Bytes) -> PageData) -> std::io::Result<Vec<u8>> {
        self.of_into(len, page, Vec::new())
    }

    /// [`Self::of`] into a reused buffer.
    fn of_into(&mut self, len: usize, page: impl FnOnce(Bytes) -> PageData, buf: Vec<u8>) -> std::io::Result<Vec<u8>> {
        self.0.inner_mut().0 = buf;
        self.0.inner_mut().0.clear();
        let spec = SerializedPageWriter::new(&mut self.0)
            .write_page(CompressedPage::new(page(zeros(len)), len))
            .map_err(io)?;
        self.0.flush()?;
        let mut head = std::mem::take(&mut self.0.inner_mut().0);
        let n = (spec.bytes_written as usize).checked_sub(len).filter(|&n| n <= head.len());
        let Some(n) = n else { return Err(std::io::Error::other("a page header longer than expected")) };
        head.truncate(n);
        Ok(head)
    }

    /// The header of a data page of `rows` rows and `len` bytes.
    fn data(&mut self, len: usize, rows: usize, encoding: Encoding, buf: Vec<u8>) -> std::io::Result<Vec<u8>> {
        self.of_into(
            len,
            |buf| PageData::DataPage {
                buf,
                num_values: rows as u32,
                encoding,
                def_level_encoding: Encoding::RLE,
                rep_level_encoding: Encoding::RLE,
                statistics: None,
            },
            buf,
        )
    }
}

impl Encoder {
    /// Encodes a chunk's rows as one page per column, when they are enough for a page
    /// and lie in one row group.
    pub fn prepare(&self, t: &Table, out: &mut Prepared) {
        if let Err(e) = self.try_prepare(t, out) {
            out.rows = 0;
            out.error = Some(e);
        }
    }

    fn try_prepare(&self, t: &Table, out: &mut Prepared) -> std::io::Result<()> {
        let l = &self.0;
        out.rows = 0;
        let metrics = &t.columns[l.axes.len()..];
        let rows = metrics.first().map_or(0, Vec::len);
        let (Some(first), Some(last)) = (t.runs.first(), t.runs.last()) else { return Ok(()) };
        let (g0, g1) = l.group(first.0);
        if !(PREPARED_MIN..=PAGE_ROWS).contains(&rows) || last.0 + last.1 as u64 > g1 {
            return Ok(());
        }
        let mut columns = l.columns(g0, g1, 0);
        let mut heads = Heads::new();
        out.pages.clear();
        for c in columns.iter_mut() {
            if let Kind::Metric { index, levels, min, max, .. } = c {
                // The common case, a column without nulls, stays in the table: the
                // writer takes it as the page's values.
                let xs = &metrics[*index];
                if let Some((lo, hi)) = finite_range(xs).filter(|_| cfg!(target_endian = "little")) {
                    (*min, *max) = (lo, hi);
                    levels.put_run(1, rows);
                    let lv = levels.finish();
                    let len = 4 + lv.len() + 8 * rows;
                    let mut head = heads.data(len, rows, Encoding::PLAIN, out.spare.pop().unwrap_or_default())?;
                    head.extend_from_slice(&(lv.len() as u32).to_le_bytes());
                    head.extend_from_slice(&lv);
                    out.pages.push(Page { head, body: Body::Table(*index) });
                    continue;
                }
            }
            if let Kind::Grid { indices, .. } = c {
                indices.out = out.spare.pop().unwrap_or_default();
            }
            let mut pos = 0;
            for &(row, count) in &t.runs {
                c.append(l, row, count as usize, metrics, pos);
                pos += count as usize;
            }
            out.pages.push(c.take_page(&mut heads, rows, out.spare.pop().unwrap_or_default())?);
        }
        out.columns = columns;
        out.rows = rows;
        Ok(())
    }
}

impl Layout {
    /// The grid rows of the row group of grid row `row`.
    fn group(&self, row: u64) -> (u64, u64) {
        let g0 = self.range.start + (row - self.range.start) / ROW_GROUP * ROW_GROUP;
        (g0, (g0 + ROW_GROUP).min(self.range.end))
    }

    /// Empty columns for pages of up to `page_rows` rows of the row group `g0..g1`:
    /// each varied field's dictionary is its axis's values at the indices the group's
    /// grid rows can have.
    fn columns(&self, g0: u64, g1: u64, page_rows: usize) -> Vec<Kind> {
        let mut columns = Vec::new();
        for (k, a) in self.axes.iter().enumerate() {
            let (lo, hi) = covered(g0, g1 - g0, self.strides[k], a.count as u64);
            let size = hi - lo + 1;
            let dict = !a.words.is_empty() || (size <= DICT_MAX && size * 4 <= g1 - g0);
            columns.push(Kind::Grid {
                axis: k,
                dict: dict.then_some((lo, hi)),
                indices: Hybrid::new(bit_width(size), page_rows),
                plain: Vec::new(),
                lo: u64::MAX,
                hi: 0,
                seen: vec![false; a.words.len()],
            });
        }
        for index in 0..self.metrics {
            columns.push(Kind::Metric {
                index,
                levels: Hybrid::new(1, 0),
                values: Vec::new(),
                nulls: 0,
                min: f64::INFINITY,
                max: f64::NEG_INFINITY,
            });
        }
        columns
    }

    /// A dictionary column's dictionary: the values of axis `axis` at indices
    /// `lo..=hi`, plain, and their count.
    fn dictionary(&self, axis: usize, (lo, hi): (u64, u64)) -> (Bytes, u32) {
        let a = &self.axes[axis];
        let mut buf = Vec::new();
        for i in lo..=hi {
            match a.words.get(i as usize) {
                Some(w) => {
                    buf.extend_from_slice(&(w.len() as u32).to_le_bytes());
                    buf.extend_from_slice(w.as_bytes());
                }
                None => buf.extend_from_slice(&a.value(i as usize).to_le_bytes()),
            }
        }
        (buf.into(), (hi - lo + 1) as u32)
    }
}

/// The lowest and highest index of an axis (stride `s`, `c` values) over the `n` grid
/// rows from `row`: a range that wraps covers them all.
fn covered(row: u64, n: u64, s: u64, c: u64) -> (u64, u64) {
    let (q0, q1) = (row / s, (row + n - 1) / s);
    let (a, b) = (q0 % c, q1 % c);
    if q1 - q0 + 1 >= c || a > b {
        (0, c - 1)
    } else {
        (a, b)
    }
}

/// The least and greatest of values that are all finite (else `None`), in eight lanes
/// so that the loop vectorizes and no lane waits on the one before.
fn finite_range(xs: &[f64]) -> Option<(f64, f64)> {
    const L: usize = 8;
    let (mut lo, mut hi) = ([f64::INFINITY; L], [f64::NEG_INFINITY; L]);
    // x · 0 is ±0 for a finite x and NaN otherwise.
    let mut finite = [0.0f64; L];
    let chunks = xs.chunks_exact(L);
    let rest = chunks.remainder();
    for c in chunks {
        for k in 0..L {
            lo[k] = if c[k] < lo[k] { c[k] } else { lo[k] };
            hi[k] = if c[k] > hi[k] { c[k] } else { hi[k] };
            finite[k] += c[k] * 0.0;
        }
    }
    for &x in rest {
        lo[0] = if x < lo[0] { x } else { lo[0] };
        hi[0] = if x > hi[0] { x } else { hi[0] };
        finite[0] += x * 0.0;
    }
    (finite.iter().all(|&f| f == 0.0))
        .then(|| (lo.iter().fold(f64::INFINITY, |a, &b| a.min(b)), hi.iter().fold(f64::NEG_INFINITY, |a, &b| a.max(b))))
}

/// Bits for the indices `0..size` (at least one).
fn bit_width(size: u64) -> u8 {
    (64 - (size.max(2) - 1).leading_zeros()) as u8
}

impl Group {
    /// Ends the current page of every column.
    fn flush_page(&mut self, heads: &mut Heads) -> std::io::Result<()> {
        let n = std::mem::take(&mut self.page_rows);
        for col in self.columns.iter_mut() {
            let page = col.kind.take_page(heads, n, Vec::new())?;
            col.push_data(page);
        }
        Ok(())
    }
}

impl Kind {
    /// The current page of `rows` rows, with its header (in `buf`); the column is
    /// empty again (its statistics stay).
    fn take_page(&mut self, heads: &mut Heads, rows: usize, buf: Vec<u8>) -> std::io::Result<Page> {
        Ok(match self {
            Kind::Grid { dict: Some(_), indices, .. } => {
                let body = indices.finish();
                let mut head = heads.data(1 + body.len(), rows, Encoding::RLE_DICTIONARY, buf)?;
                head.push(indices.width);
                Page { head, body: Body::Bytes(body) }
            }
            Kind::Grid { dict: None, plain, .. } => {
                let head = heads.data(plain.len(), rows, Encoding::PLAIN, buf)?;
                Page { head, body: Body::Bytes(std::mem::take(plain)) }
            }
            Kind::Metric { levels, values, .. } => {
                // Version 1 pages: the levels' length, the levels, the values.
                let lv = levels.finish();
                let mut head = heads.data(4 + lv.len() + values.len(), rows, Encoding::PLAIN, buf)?;
                head.extend_from_slice(&(lv.len() as u32).to_le_bytes());
                head.extend_from_slice(&lv);
                Page { head, body: Body::Bytes(std::mem::take(values)) }
            }
        })
    }

    /// Adds the statistics of another page of the same column.
    fn merge(&mut self, other: &Kind) {
        match (self, other) {
            (Kind::Grid { lo, hi, seen, .. }, Kind::Grid { lo: l, hi: h, seen: s, .. }) => {
                (*lo, *hi) = ((*lo).min(*l), (*hi).max(*h));
                for (a, b) in seen.iter_mut().zip(s) {
                    *a |= *b;
                }
            }
            (Kind::Metric { nulls, min, max, .. }, Kind::Metric { nulls: n, min: l, max: h, .. }) => {
                *nulls += n;
                (*min, *max) = (min.min(*l), max.max(*h));
            }
            _ => {}
        }
    }
}

impl Column {
    /// Adds a data page.
    fn push_data(&mut self, page: Page) {
        self.pages.push(page);
        self.data_pages += 1;
    }

    /// What the row group needs to know of the chunk: `rows` rows, `size` bytes from
    /// file offset `at`, the first data page at `data_at`.
    fn metadata(
        &self,
        descr: parquet::schema::types::ColumnDescPtr,
        axes: &[Axis],
        rows: u64,
        at: u64,
        data_at: u64,
        size: u64,
    ) -> std::io::Result<ColumnChunkMetaData> {
        let data_pages = self.data_pages;
        let size = size as i64;
        let data_page = |encoding| PageEncodingStats { page_type: PageType::DATA_PAGE, encoding, count: data_pages };
        let (encodings, pages, statistics) = match &self.kind {
            Kind::Grid { axis, dict, lo, hi, seen, .. } => {
                let a = &axes[*axis];
                let statistics: Statistics = if a.words.is_empty() {
                    let (x, y) = (a.value(*lo as usize), a.value(*hi as usize));
                    let (min, max) = zero_signs(x.min(y), x.max(y));
                    ValueStatistics::new(Some(min), Some(max), None, Some(0), false)
                        .with_backwards_compatible_min_max(true)
                        .into()
                } else {
                    let present = a.words.iter().zip(seen).filter(|w| *w.1).map(|w| *w.0);
                    let min = present.clone().min().map(ByteArray::from);
                    let max = present.max().map(ByteArray::from);
                    ValueStatistics::new(min, max, None, Some(0), false).into()
                };
                match dict {
                    Some(_) => (
                        vec![Encoding::PLAIN, Encoding::RLE_DICTIONARY],
                        vec![
                            PageEncodingStats {
                                page_type: PageType::DICTIONARY_PAGE,
                                encoding: Encoding::PLAIN,
                                count: 1,
                            },
                            data_page(Encoding::RLE_DICTIONARY),
                        ],
                        statistics,
                    ),
                    None => (vec![Encoding::PLAIN], vec![data_page(Encoding::PLAIN)], statistics),
                }
            }
            &Kind::Metric { nulls, min, max, .. } => {
                let (min, max) = if min <= max { zero_signs(min, max) } else { (f64::NAN, f64::NAN) };
                let has = min.is_finite();
                let statistics = ValueStatistics::new(has.then_some(min), has.then_some(max), None, Some(nulls), false)
                    .with_backwards_compatible_min_max(true)
                    .into();
                (vec![Encoding::PLAIN, Encoding::RLE], vec![data_page(Encoding::PLAIN)], statistics)
            }
        };
        ColumnChunkMetaData::builder(descr)
            .set_compression(Compression::UNCOMPRESSED)
            .set_encodings(encodings)
            .set_page_encoding_stats(pages)
            .set_total_compressed_size(size)
            .set_total_uncompressed_size(size)
            .set_num_values(rows as i64)
            .set_data_page_offset(data_at as i64)
            .set_dictionary_page_offset(self.dict.then_some(at as i64))
            .set_statistics(statistics)
            .build()
            .map_err(io)
    }
}

impl Kind {
    /// Appends `m` valid rows, grid rows `row..row + m`, whose metrics are
    /// `metrics[j][pos..pos + m]`.
    fn append(&mut self, l: &Layout, row: u64, m: usize, metrics: &[Vec<f64>], pos: usize) {
        match self {
            Kind::Grid { axis, dict, indices, plain, lo, hi, seen } => {
                let (a, s, c) = (&l.axes[*axis], l.strides[*axis], l.axes[*axis].count as u64);
                let (x, y) = covered(row, m as u64, s, c);
                (*lo, *hi) = ((*lo).min(x), (*hi).max(y));
                if !seen.is_empty() {
                    let (q0, q1) = (row / s, (row + m as u64 - 1) / s);
                    for q in q0..=q1.min(q0 + c) {
                        seen[(q % c) as usize] = true;
                    }
                }
                let mut i = (row / s) % c;
                let mut off = row % s;
                let mut left = m as u64;
                if s == 1 {
                    // The innermost axis counts: one index a row, in runs up to its end.
                    while left > 0 {
                        let take = (c - i).min(left);
                        match dict {
                            Some((d, _)) => indices.put_counting((i - *d) as u32, take as usize),
                            None => {
                                (i..i + take).for_each(|j| plain.extend_from_slice(&a.value(j as usize).to_le_bytes()))
                            }
                        }
                        left -= take;
                        i = (i + take) % c;
                    }
                    return;
                }
                while left > 0 {
                    let take = (s - off).min(left);
                    match dict {
                        Some((d, _)) => indices.put_run((i - *d) as u32, take as usize),
                        None => {
                            let v = a.value(i as usize).to_le_bytes();
                            for _ in 0..take {
                                plain.extend_from_slice(&v);
                            }
                        }
                    }
                    left -= take;
                    off = 0;
                    i += 1;
                    if i == c {
                        i = 0;
                    }
                }
            }
            Kind::Metric { index, levels, values, nulls, min, max } => {
                let xs = &metrics[*index][pos..pos + m];
                let (mut lo, mut hi) = (*min, *max);
                if let Some((l, h)) = finite_range(xs) {
                    levels.put_run(1, m);
                    let at = values.len();
                    values.resize(at + 8 * m, 0);
                    for (d, x) in values[at..].chunks_exact_mut(8).zip(xs) {
                        d.copy_from_slice(&x.to_le_bytes());
                    }
                    (lo, hi) = (lo.min(l), hi.max(h));
                } else {
                    // A metric the CSV leaves empty is null here: a level 0 and no value.
                    for &x in xs {
                        if x.is_finite() {
                            levels.put(1);
                            values.extend_from_slice(&x.to_le_bytes());
                            lo = lo.min(x);
                            hi = hi.max(x);
                        } else {
                            levels.put(0);
                            *nulls += 1;
                        }
                    }
                }
                (*min, *max) = (lo, hi);
            }
        }
    }
}

/// Parquet's rule for a zero at either end of a range: the minimum is -0 and the
/// maximum +0, so that both zeros lie within it.
fn zero_signs(min: f64, max: f64) -> (f64, f64) {
    (if min == 0.0 { -0.0 } else { min }, if max == 0.0 { 0.0 } else { max })
}

/// Parquet's run-length / bit-packed hybrid encoding of small unsigned integers (the
/// dictionary indices and the definition levels).
struct Hybrid {
    width: u8,
    out: Vec<u8>,
    /// Values waiting to be packed as a group of eight.
    group: [u32; 8],
    pending: usize,
    /// Where the open bit-packed run's header byte is, and its groups so far.
    header: Option<usize>,
    groups: u8,
}

impl Hybrid {
    /// An encoder with room for `rows` bit-packed values.
    fn new(width: u8, rows: usize) -> Hybrid {
        let out = Vec::with_capacity(rows * width as usize / 8 + rows / 504 + 16);
        Hybrid { width, out, group: [0; 8], pending: 0, header: None, groups: 0 }
    }

    /// One value, bit-packed.
    #[inline]
    fn put(&mut self, v: u32) {
        self.group[self.pending] = v;
        self.pending += 1;
        if self.pending == 8 {
            self.pack();
        }
    }

    /// `v, v + 1, ..., v + len - 1`, bit-packed.
    fn put_counting(&mut self, mut v: u32, mut len: usize) {
        while self.pending != 0 && len > 0 {
            self.put(v);
            v += 1;
            len -= 1;
        }
        // Eight values from v pack as v·Σ 2^(iw) + Σ i·2^(iw): each is below 2^w, so the
        // fields do not carry into each other.
        let w = self.width as u32;
        let (ones, steps) = (0..8u32).fold((0u128, 0u128), |(o, s), i| (o | 1 << (i * w), s | (i as u128) << (i * w)));
        while len >= 8 {
            self.pack_bits(v as u128 * ones + steps);
            v += 8;
            len -= 8;
        }
        for j in 0..len as u32 {
            self.put(v + j);
        }
    }

    /// `len` copies of a value: a run when long enough, else bit-packed.
    fn put_run(&mut self, v: u32, mut len: usize) {
        while self.pending != 0 && len > 0 {
            self.put(v);
            len -= 1;
        }
        if len < 8 {
            for _ in 0..len {
                self.put(v);
            }
            return;
        }
        self.close_packed();
        let mut header = (len as u64) << 1;
        while header >= 0x80 {
            self.out.push(header as u8 | 0x80);
            header >>= 7;
        }
        self.out.push(header as u8);
        self.out.extend_from_slice(&v.to_le_bytes()[..(self.width as usize).div_ceil(8)]);
    }

    #[inline]
    fn pack(&mut self) {
        // Eight values of w bits are w bytes, least significant bits first; w is at
        // most 16 (DICT_MAX), so they fit one u128.
        let w = self.width as u32;
        let acc = self.group.iter().enumerate().fold(0u128, |acc, (i, &v)| acc | (v as u128) << (i as u32 * w));
        self.pending = 0;
        self.pack_bits(acc);
    }

    /// A group of eight values, packed into the low `8 * width` bits of `acc`.
    #[inline]
    fn pack_bits(&mut self, acc: u128) {
        if self.header.is_none() {
            self.header = Some(self.out.len());
            self.out.push(0);
            self.groups = 0;
        }
        // All sixteen bytes, then the unused ones dropped: a copy of fixed length
        // inlines, where one of `width` bytes is a call.
        let keep = self.out.len() + self.width as usize;
        self.out.extend_from_slice(&acc.to_le_bytes());
        self.out.truncate(keep);
        self.groups += 1;
        // A one-byte header counts at most 63 groups.
        if self.groups == 63 {
            self.close_packed();
        }
    }

    fn close_packed(&mut self) {
        if let Some(h) = self.header.take() {
            self.out[h] = (self.groups << 1) | 1;
        }
    }

    /// The page's encoded values (the last group padded with zeros, which readers skip
    /// as they know the page's count); the encoder is empty again.
    fn finish(&mut self) -> Vec<u8> {
        while self.pending != 0 {
            self.put(0);
        }
        self.close_packed();
        std::mem::take(&mut self.out)
    }
}
