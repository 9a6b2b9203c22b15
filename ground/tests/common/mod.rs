//! A small capture built frame by frame with `shared::wire`, for the CLI tests.
#![allow(dead_code)]
use freedrop_shared::wire::{
    self, Axis, Body, Channel, Description, Encoding, Event, EventKind, FirmwareVersion, Frame,
    Group, SampleBlock, SensorKind, VERSION,
};

pub fn frame(seq: u32, time_us: u64, body: Body<'_>) -> Vec<u8> {
    let mut buf = vec![0u8; wire::MAX_FRAME];
    let n = wire::encode_frame(
        &Frame {
            version: VERSION,
            seq,
            time_us,
            body,
        },
        &mut buf,
    )
    .unwrap();
    buf.truncate(n);
    buf
}

/// Two channels (QBBI, GAZMBNI) at 1,000 sets/s: description, armed, 10 blocks of 10 sets
/// (QBBI counts = set index, GAZMBNI = −index), release at set 30, disarmed after 100 sets:
/// 14 frames.
pub fn capture() -> Vec<u8> {
    capture_described(1000, 0.5)
}

/// [`capture`] with its description's sample rate and QBBI scale replaced.
pub fn capture_described(sample_rate_hz: u32, qbbi_scale: f32) -> Vec<u8> {
    let mut channels = heapless::Vec::new();
    let ch = |name, kind, axis, scale, saturation| Channel {
        name,
        part: "TEST",
        kind,
        axis,
        group: 0,
        location: [0.5, 0.0, 0.0],
        range: 100.0,
        scale,
        offset: 0.0,
        saturation,
    };
    channels
        .push(ch("QBBI", SensorKind::RateGyro, Axis::Y, qbbi_scale, 200))
        .unwrap();
    channels
        .push(ch("GAZMBNI", SensorKind::Accelerometer, Axis::Z, 0.25, 50))
        .unwrap();
    let d = Description {
        firmware: FirmwareVersion {
            major: 1,
            minor: 2,
            patch: 3,
        },
        model_id: "M",
        encoding: Encoding::Rice,
        groups: [Group {
            rate_hz: sample_rate_hz,
            block_len: 10,
        }]
        .into_iter()
        .collect(),
        channels,
    };
    let id = d.id().unwrap();
    let mut out = frame(0, 0, Body::Description(d));
    out.extend(frame(
        1,
        0,
        Body::Event(Event {
            sample: 0,
            replay: false,
            kind: EventKind::Armed,
        }),
    ));
    let mut seq = 2;
    for b in 0..10u32 {
        if b == 3 {
            out.extend(frame(
                seq,
                30_000,
                Body::Event(Event {
                    sample: 30,
                    replay: false,
                    kind: EventKind::Release {
                        source: freedrop_shared::wire::ReleaseSource::Input,
                    },
                }),
            ));
            seq += 1;
        }
        let samples: Vec<i16> = (0..10)
            .flat_map(|i| {
                let k = (b * 10 + i) as i16;
                [k, -k]
            })
            .collect();
        let mut payload = vec![0u8; 256];
        let n = wire::samples::encode(&samples, 2, Encoding::Rice, &mut payload).unwrap();
        out.extend(frame(
            seq,
            u64::from(b) * 10_000,
            Body::Samples(SampleBlock {
                description: id,
                group: 0,
                first_sample: b * 10,
                sets: 10,
                channels: 2,
                encoding: Encoding::Rice,
                saturated: 0,
                unsent: 0,
                replay: false,
                data: &payload[..n],
            }),
        ));
        seq += 1;
    }
    out.extend(frame(
        seq,
        100_000,
        Body::Event(Event {
            sample: 100,
            replay: false,
            kind: EventKind::Disarmed { lost: None },
        }),
    ));
    out
}
