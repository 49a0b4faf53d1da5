//! Unit tests of `records.rs`.

use super::*;

/// Step `k` of a made-up run: every column a different function of `k`.
fn record(k: usize) -> StepRecord {
    let x = k as f64;
    StepRecord {
        t: x * 1e-3,
        position: x.sin(),
        velocity: x.cos(),
        count: 3 * k as i64 - 7,
        velocity_estimate: 0.5 * x,
        window: k as i64 % 5,
        torque: -x,
        ref_position: x * x,
        ref_velocity: 2.0 * x,
        error: 1.0 / (x + 1.0),
        stuck: k % 3 == 0,
        link_position: x + 0.25,
        link_velocity: x - 0.25,
    }
}

fn records(n: usize) -> Records {
    let mut r = Records::with_capacity(n);
    (0..n).for_each(|k| r.push(&record(k)));
    r
}

#[test]
fn columns_give_back_each_record_and_a_ragged_column_is_named() {
    let r = records(9);
    assert_eq!(r.len(), 9);
    for k in 0..9 {
        assert_eq!(r.record(k), record(k), "{k}");
    }
    assert_eq!(r.ragged_column(), None);
    let names: Vec<&str> = r.clone().into_columns().iter().map(|c| c.0).collect();
    let schema: Vec<&str> = STEP_COLUMNS.iter().map(|c| c.name).collect();
    assert_eq!(names, schema);
    // The first column whose length differs from t's, with that length.
    let mut short = r.clone();
    short.torque.pop();
    short.stuck.truncate(2);
    assert_eq!(short.ragged_column(), Some(("torque", 8)));
    let mut long = r.clone();
    long.link_velocity.push(0.0);
    assert_eq!(long.ragged_column(), Some(("link_velocity", 10)));
    let mut only_t = r;
    only_t.t.push(1.0);
    assert_eq!(only_t.ragged_column(), Some(("position", 9)));
}

#[test]
fn a_block_holds_the_bits_of_each_column_and_stops_at_an_error() {
    let mut k = 0;
    let block = RecordBlock::fill(6, || -> Result<StepRecord, ()> {
        k += 1;
        Ok(record(k - 1))
    })
    .unwrap();
    assert_eq!((block.steps, block.data.len()), (6, 6 * STEP_COLUMNS.len()));
    let column = |i: usize| &block.data[i * 6..(i + 1) * 6];
    let want = records(6);
    for (i, (name, values)) in want.into_columns().into_iter().enumerate() {
        let bits: Vec<u64> = match values {
            Column::F64(v) => v.iter().map(|x| x.to_bits()).collect(),
            Column::I64(v) => v.iter().map(|&x| x as u64).collect(),
            Column::Bool(v) => v.iter().map(|&x| u64::from(x)).collect(),
        };
        assert_eq!(bits, column(i), "{name}");
    }
    let mut calls = 0;
    let failed = RecordBlock::fill(6, || {
        calls += 1;
        if calls == 3 {
            Err("third")
        } else {
            Ok(record(calls))
        }
    });
    assert_eq!((failed, calls), (Err("third"), 3));
    let empty = RecordBlock::fill(0, || -> Result<StepRecord, ()> { panic!("no step") });
    assert_eq!(empty.unwrap().data.len(), 0);
}

#[test]
fn the_recorder_keeps_what_the_recording_asks() {
    let kept = |recording: Recording, n: usize| {
        let mut r = Recorder::<Records>::new(recording, n as u64).unwrap();
        (0..n).for_each(|k| r.offer(&record(k)));
        assert_eq!(r.records().len(), r.clone().into_records().len());
        // Kept in one block instead: the same records, bit for bit.
        let mut b = Recorder::<BlockKeeper>::new(recording, n as u64).unwrap();
        (0..n).for_each(|k| b.offer(&record(k)));
        let block = b.into_records();
        assert_eq!(block.to_records(), r.clone().into_records());
        assert_eq!(block.data.len(), STEP_COLUMNS.len() * block.steps);
        r.into_records().count
    };
    let counts = |ks: &[usize]| ks.iter().map(|&k| record(k).count).collect::<Vec<_>>();
    assert_eq!(kept(Recording::All, 5), counts(&[0, 1, 2, 3, 4]));
    assert_eq!(kept(Recording::Every(1), 3), counts(&[0, 1, 2]));
    assert_eq!(kept(Recording::Every(3), 10), counts(&[0, 3, 6, 9]));
    assert_eq!(kept(Recording::Every(3), 9), counts(&[0, 3, 6]));
    assert_eq!(kept(Recording::Every(20), 10), counts(&[0]));
    assert_eq!(kept(Recording::None, 10), counts(&[]));
    // Room for every record kept, reserved up front.
    let r = Recorder::<Records>::new(Recording::Every(4), 10).unwrap();
    assert!(r.records().t.capacity() >= 3 && r.records().stuck.capacity() >= 3);
    let b = Recorder::<BlockKeeper>::new(Recording::Every(4), 10).unwrap();
    assert_eq!(b.into_records().steps, 0);
    for e in [
        Recorder::<Records>::new(Recording::Every(0), 10).unwrap_err(),
        Recorder::<BlockKeeper>::new(Recording::Every(0), 10).unwrap_err(),
    ] {
        assert!(e.to_string().contains("record"), "{e}");
    }
    for e in [
        Recorder::<Records>::new(Recording::All, u64::MAX / 64).unwrap_err(),
        Recorder::<BlockKeeper>::new(Recording::All, u64::MAX / 64).unwrap_err(),
        Recorder::<BlockKeeper>::new(Recording::All, 1 << 40).unwrap_err(),
    ] {
        assert!(matches!(e, CoreError::OutOfMemory { .. }), "{e}");
    }
    // The size refused is the block's: 8 bytes per column per record.
    match BlockKeeper::with_room(1 << 40) {
        Err(CoreError::OutOfMemory { bytes, .. }) => {
            assert_eq!(bytes, (1u128 << 40) * 8 * STEP_COLUMNS.len() as u128)
        }
        other => panic!("{other:?}"),
    }
    // Recording nothing reserves nothing, however long the run.
    assert!(Recorder::<Records>::new(Recording::None, u64::MAX).is_ok());
    assert!(Recorder::<BlockKeeper>::new(Recording::None, u64::MAX).is_ok());
}

#[test]
fn a_block_of_fewer_records_than_its_room_is_compacted() {
    // A run stopped after 3 of 7 records: each column follows the last,
    // the values those of the 3 kept.
    let mut b = Recorder::<BlockKeeper>::new(Recording::All, 7).unwrap();
    (0..3).for_each(|k| b.offer(&record(k)));
    let block = b.into_records();
    assert_eq!((block.steps, block.data.len()), (3, 3 * STEP_COLUMNS.len()));
    let records = block.to_records();
    assert_eq!(records.len(), 3);
    for k in 0..3 {
        assert_eq!(records.record(k), record(k));
    }
    // Column 3 is the count.
    assert_eq!(STEP_COLUMNS[3].name, "count");
    assert_eq!(
        block.column_bits(3),
        [0, 1, 2].map(|k| record(k).count as u64)
    );
}
