//! The column batches of the Rerun recorder: rows of scalars, line strips and bar charts
//! buffered per entity and sent with `send_columns` (bounded memory, few calls).

use crate::RecorderError;
use crate::rerun_entities::TIMELINE;
use rerun::{RecordingStream, TimeColumn};

/// Scalar columns sharing one time column, sent together by `send_columns`.
pub(crate) struct SeriesBatch {
    /// (entity path, values per row)
    pub(crate) columns: Vec<(String, usize)>,
    pub(crate) times_ns: Vec<i64>,
    pub(crate) values: Vec<Vec<f64>>,
}

impl SeriesBatch {
    pub(crate) fn new(columns: Vec<(String, usize)>, capacity: usize) -> Self {
        let values = columns
            .iter()
            .map(|(_, width)| Vec::with_capacity(capacity * width))
            .collect();
        Self {
            columns,
            times_ns: Vec::with_capacity(capacity),
            values,
        }
    }

    pub(crate) fn rows(&self) -> usize {
        self.times_ns.len()
    }

    /// One row: `row` concatenates every column's values (missing values are NaN: a gap).
    pub(crate) fn push(&mut self, ns: i64, row: impl IntoIterator<Item = f64>) {
        self.times_ns.push(ns);
        let mut row = row.into_iter();
        for ((_, width), values) in self.columns.iter().zip(&mut self.values) {
            for _ in 0..*width {
                values.push(row.next().unwrap_or(f64::NAN));
            }
        }
    }

    pub(crate) fn send(
        &mut self,
        rec: &RecordingStream,
        destination: &str,
    ) -> Result<(), RecorderError> {
        if self.times_ns.is_empty() {
            return Ok(());
        }
        let times = std::mem::take(&mut self.times_ns);
        let rows = times.len();
        for ((path, width), values) in self.columns.iter().zip(&mut self.values) {
            let scalars = rerun::Scalars::new(values.drain(..));
            let columns = scalars
                .columns(std::iter::repeat_n(*width, rows))
                .map_err(|e| serialization(destination, e))?;
            rec.send_columns(
                path.as_str(),
                [TimeColumn::new_duration_nanos(
                    TIMELINE,
                    times.iter().copied(),
                )],
                columns,
            )
            .map_err(|e| stream_error(destination, e))?;
        }
        self.times_ns = times;
        self.times_ns.clear();
        Ok(())
    }
}

/// Line strips of one entity, one strip per row, with a label each.
///
/// Kept flat (every point's x, y, z one after the other; every label in one string) and handed
/// to Rerun as the Arrow arrays its `LineStrip3D` and `Text` components serialise to (the same
/// data types and values, see the tests), without a `Vec` per strip and the copies of the
/// generic serialiser.
pub(crate) struct StripBatch {
    pub(crate) entity: String,
    /// Drawing slot: 0 = deflection, k = mode shape k.
    pub(crate) slot: usize,
    pub(crate) times_ns: Vec<i64>,
    /// x, y, z of every point, strip after strip.
    pub(crate) coords: Vec<f32>,
    /// Strip i has the points `point_offsets[i]..point_offsets[i + 1]` (starts at 0).
    pub(crate) point_offsets: Vec<i32>,
    /// Every label, one after the other; label i is `label_offsets[i]..label_offsets[i + 1]`.
    pub(crate) labels: String,
    pub(crate) label_offsets: Vec<i32>,
}

/// Strips of a batch above this many coordinates or label bytes are sent before the next row
/// (Arrow's 32-bit offsets must not overflow, whatever `batch_rows` is).
pub(crate) const STRIP_BATCH_LIMIT: usize = 1 << 28;

impl StripBatch {
    pub(crate) fn new(entity: String, slot: usize) -> Self {
        Self {
            entity,
            slot,
            times_ns: Vec::new(),
            coords: Vec::new(),
            point_offsets: vec![0],
            labels: String::new(),
            label_offsets: vec![0],
        }
    }

    pub(crate) fn rows(&self) -> usize {
        self.times_ns.len()
    }

    /// Whether the next row could overflow the offsets: send first.
    pub(crate) fn full(&self) -> bool {
        self.coords.len() >= STRIP_BATCH_LIMIT || self.labels.len() >= STRIP_BATCH_LIMIT
    }

    /// One row: a strip and its label (written by `label`).
    pub(crate) fn push(
        &mut self,
        ns: i64,
        points: impl IntoIterator<Item = [f32; 3]>,
        label: impl FnOnce(&mut String),
    ) {
        self.times_ns.push(ns);
        for point in points {
            self.coords.extend_from_slice(&point);
        }
        // Both below STRIP_BATCH_LIMIT < i32::MAX (see `full`).
        self.point_offsets.push((self.coords.len() / 3) as i32);
        label(&mut self.labels);
        self.label_offsets.push(self.labels.len() as i32);
    }

    /// The rows as `LineStrips3D` strips and labels, emptying the batch.
    pub(crate) fn take_archetype(
        &mut self,
    ) -> Result<rerun::LineStrips3D, rerun::SerializationError> {
        use rerun::Loggable as _;
        use rerun::external::arrow::array::{
            ArrayRef, FixedSizeListArray, Float32Array, ListArray, StringArray,
        };
        use rerun::external::arrow::buffer::{Buffer, OffsetBuffer, ScalarBuffer};
        use rerun::external::arrow::datatypes::DataType;
        use rerun::external::arrow::error::ArrowError;
        use std::sync::Arc;

        let unexpected = |what: &str, data_type: DataType| {
            ArrowError::SchemaError(format!("unexpected Rerun data type of {what}: {data_type}"))
        };
        // List<FixedSizeList<f32, 3>>, fields as Rerun declares them.
        let DataType::List(strip_field) = rerun::components::LineStrip3D::arrow_datatype() else {
            return Err(unexpected(
                "LineStrip3D",
                rerun::components::LineStrip3D::arrow_datatype(),
            )
            .into());
        };
        let DataType::FixedSizeList(coord_field, 3) = strip_field.data_type().clone() else {
            return Err(unexpected("Vec3D", strip_field.data_type().clone()).into());
        };
        let coords = Float32Array::new(ScalarBuffer::from(std::mem::take(&mut self.coords)), None);
        let points = FixedSizeListArray::try_new(coord_field, 3, Arc::new(coords), None)?;
        let point_offsets = std::mem::replace(&mut self.point_offsets, vec![0]);
        let strips = ListArray::try_new(
            strip_field,
            OffsetBuffer::new(ScalarBuffer::from(point_offsets)),
            Arc::new(points),
            None,
        )?;
        if rerun::components::Text::arrow_datatype() != DataType::Utf8 {
            return Err(unexpected("Text", rerun::components::Text::arrow_datatype()).into());
        }
        let label_offsets = std::mem::replace(&mut self.label_offsets, vec![0]);
        let labels = StringArray::try_new(
            OffsetBuffer::new(ScalarBuffer::from(label_offsets)),
            Buffer::from(std::mem::take(&mut self.labels).into_bytes()),
            None,
        )?;
        let mut archetype = rerun::LineStrips3D::update_fields();
        archetype.strips = Some(rerun::SerializedComponentBatch::new(
            Arc::new(strips) as ArrayRef,
            rerun::LineStrips3D::descriptor_strips(),
        ));
        archetype.labels = Some(rerun::SerializedComponentBatch::new(
            Arc::new(labels) as ArrayRef,
            rerun::LineStrips3D::descriptor_labels(),
        ));
        Ok(archetype)
    }

    pub(crate) fn send(
        &mut self,
        rec: &RecordingStream,
        destination: &str,
    ) -> Result<(), RecorderError> {
        if self.times_ns.is_empty() {
            return Ok(());
        }
        let times = std::mem::take(&mut self.times_ns);
        let strips = self
            .take_archetype()
            .and_then(rerun::LineStrips3D::columns_of_unit_batches)
            .map_err(|e| serialization(destination, e))?;
        rec.send_columns(
            self.entity.as_str(),
            [TimeColumn::new_duration_nanos(TIMELINE, times)],
            strips,
        )
        .map_err(|e| stream_error(destination, e))
    }
}

/// Bar charts of one entity, one chart per row, all over the same abscissa (T(x) over the
/// stations): buffered like the other batches instead of one `log` call (and one row for the
/// batcher thread to concatenate) per chart.
pub(crate) struct BarBatch {
    pub(crate) entity: &'static str,
    pub(crate) abscissa: Vec<f64>,
    pub(crate) times_ns: Vec<i64>,
    pub(crate) values: Vec<Vec<f64>>,
}

impl BarBatch {
    pub(crate) fn new(entity: &'static str, abscissa: Vec<f64>) -> Self {
        Self {
            entity,
            abscissa,
            times_ns: Vec::new(),
            values: Vec::new(),
        }
    }

    pub(crate) fn rows(&self) -> usize {
        self.times_ns.len()
    }

    pub(crate) fn push(&mut self, ns: i64, values: &[f64]) {
        self.times_ns.push(ns);
        self.values.push(values.to_vec());
    }

    pub(crate) fn send(
        &mut self,
        rec: &RecordingStream,
        destination: &str,
    ) -> Result<(), RecorderError> {
        if self.times_ns.is_empty() {
            return Ok(());
        }
        let times = std::mem::take(&mut self.times_ns);
        let rows = times.len();
        let charts = rerun::BarChart::update_fields()
            .with_many_values(self.values.drain(..))
            .with_many_abscissa(std::iter::repeat_n(self.abscissa.clone(), rows))
            .columns_of_unit_batches()
            .map_err(|e| serialization(destination, e))?;
        rec.send_columns(
            self.entity,
            [TimeColumn::new_duration_nanos(TIMELINE, times)],
            charts,
        )
        .map_err(|e| stream_error(destination, e))
    }
}

/// The first `n` values of `v`, NaN (a gap) where it is shorter.
pub(crate) fn padded(v: &[f64], n: usize) -> impl Iterator<Item = f64> + '_ {
    (0..n).map(move |j| v.get(j).copied().unwrap_or(f64::NAN))
}

pub(crate) fn stream_error(
    destination: &str,
    source: rerun::RecordingStreamError,
) -> RecorderError {
    RecorderError::Rerun {
        destination: destination.to_owned(),
        source: Box::new(source),
    }
}

pub(crate) fn serialization(destination: &str, source: rerun::SerializationError) -> RecorderError {
    RecorderError::RerunSerialization {
        destination: destination.to_owned(),
        source: Box::new(source),
    }
}
