//! Channel tables: which sensor feeds which channel, where it sits, and its calibration — the
//! contents of the stream's self-description (`shared::wire::Channel`).
//!
//! - [`standard_9`]: the instrumented tank's nine channels — a three-axis ADXL375 at the cg
//!   (GAXMBBI…), three ADXRS649 rate gyros (PBBI, QBBI, RBBI) and a three-axis ±500 g analog
//!   accelerometer at the nose (GAXMBNI…), the last six through the AD7689;
//! - [`gyro_free_6`]: six single-axis ±500 g accelerometers in three pairs, from which angular
//!   acceleration follows without gyros (a pair on the X_B axis gives DQBBI and DRBBI; a pair
//!   across the body gives DPBBI);
//! - [`saturation_mask`]: which channels of a sample set are at the saturation count their
//!   table gives;
//! - [`table_group_rate`]: the table groups' rates — each channel's `group` in a table names
//!   the sensor group its part belongs to: 0 the analog channels converted every base tick,
//!   [`ADXL375_GROUP`] the ADXL375 triad at its output data rate (`groups` makes the stream's
//!   groups of them at a base rate).
use crate::drivers::{ad7689, adxl375};
use freedrop_shared::wire::{Axis, Channel, MAX_CHANNELS, SensorKind};

/// A channel table.
pub type Layout = heapless::Vec<Channel<'static>, MAX_CHANNELS>;

/// The table group of the ADXL375 triad.
pub const ADXL375_GROUP: u8 = 1;

/// The rate of a table group, samples per second: `u32::MAX` for group 0 (the base rate,
/// whatever it is), the ADXL375's output data rate ([`adxl375::OUTPUT_RATE_HZ`]) for
/// [`ADXL375_GROUP`]; `None` for a group no table uses (its channels go in group 0).
pub fn table_group_rate(group: u8) -> Option<u32> {
    match group {
        0 => Some(u32::MAX),
        ADXL375_GROUP => Some(adxl375::OUTPUT_RATE_HZ),
        _ => None,
    }
}

/// Bit c set when channel c of `set` is at or beyond its saturation count (|count|, as the
/// layout gives them).
pub fn saturation_mask<const C: usize>(set: &[i16; C], saturation: &[u16; C]) -> u32 {
    let mut m = 0;
    for (c, (&v, &s)) in set.iter().zip(saturation.iter()).enumerate() {
        if v.unsigned_abs() >= s {
            m |= 1 << c;
        }
    }
    m
}

/// ADXRS649 (Analog Devices): ±20,000 °/s, 0.1 mV/(°/s) typical, null at 2.5 V — through the
/// AD7689 at 5 V / 65,536 per count: 0.763 °/s = 0.01332 rad/s per count.
pub const GYRO_RAD_S_PER_COUNT: f32 =
    ad7689::VOLTS_PER_COUNT / 0.0001 * (core::f32::consts::PI / 180.0);
/// ADXRS649 range, rad/s (±20,000 °/s).
pub const GYRO_RANGE_RAD_S: f32 = 20_000.0 * core::f32::consts::PI / 180.0;
/// ADXL001-500 (Analog Devices): ±500 g, 3.3 mV/g typical at 5 V supply, null at half supply —
/// through the AD7689: 0.0231 g per count.
pub const HIGH_G_PER_COUNT: f32 = ad7689::VOLTS_PER_COUNT / 0.0033;
/// ±500 g.
pub const HIGH_G_RANGE: f32 = 500.0;

/// The count at which a sensor of ± `range` reads full scale (the sensor saturates before the
/// converter does), capped at the converter's rail.
fn saturation(range: f32, scale: f32) -> i16 {
    let c = range / scale;
    if c >= f32::from(ad7689::SATURATION) {
        ad7689::SATURATION
    } else {
        c as i16
    }
}

#[allow(clippy::too_many_arguments)]
fn accel(
    name: &'static str,
    part: &'static str,
    group: u8,
    axis: Axis,
    at: [f32; 3],
    range: f32,
    scale: f32,
    saturation: i16,
) -> Channel<'static> {
    Channel {
        name,
        part,
        kind: SensorKind::Accelerometer,
        axis,
        group,
        location: at,
        range,
        scale,
        offset: 0.0,
        saturation,
    }
}

/// The nine-channel layout; `nose` is the nose accelerometer's (XBNB, YBNB, ZBNB), ft.
pub fn standard_9(nose: [f32; 3]) -> Layout {
    let mut l = Layout::new();
    let cg = [0.0; 3];
    let a = |n, ax| {
        accel(
            n,
            "ADXL375",
            ADXL375_GROUP,
            ax,
            cg,
            200.0,
            adxl375::SCALE_G,
            adxl375::SATURATION,
        )
    };
    let g = |n, ax| Channel {
        name: n,
        part: "ADXRS649",
        kind: SensorKind::RateGyro,
        axis: ax,
        group: 0,
        location: cg,
        range: GYRO_RANGE_RAD_S,
        scale: GYRO_RAD_S_PER_COUNT,
        offset: 0.0,
        saturation: saturation(GYRO_RANGE_RAD_S, GYRO_RAD_S_PER_COUNT),
    };
    let h = |n, ax| {
        accel(
            n,
            "ADXL001-500",
            0,
            ax,
            nose,
            HIGH_G_RANGE,
            HIGH_G_PER_COUNT,
            saturation(HIGH_G_RANGE, HIGH_G_PER_COUNT),
        )
    };
    for c in [
        a("GAXMBBI", Axis::X),
        a("GAYMBBI", Axis::Y),
        a("GAZMBBI", Axis::Z),
        g("PBBI", Axis::X),
        g("QBBI", Axis::Y),
        g("RBBI", Axis::Z),
        h("GAXMBNI", Axis::X),
        h("GAYMBNI", Axis::Y),
        h("GAZMBNI", Axis::Z),
    ] {
        let _ = l.push(c);
    }
    l
}

/// Table 1's run 205 layout, "accelerometers at nose instead of CG": the ADXL375 triad at
/// the nose (GAXMBNI…), the gyros, and the ±500 g analog triad at the cg (GAXMBBI…).
pub fn nose_9(nose: [f32; 3]) -> Layout {
    let mut l = Layout::new();
    for c in standard_9(nose).iter() {
        let mut c = *c;
        let swapped = match c.name {
            "GAXMBBI" => Some(("GAXMBNI", nose)),
            "GAYMBBI" => Some(("GAYMBNI", nose)),
            "GAZMBBI" => Some(("GAZMBNI", nose)),
            "GAXMBNI" => Some(("GAXMBBI", [0.0; 3])),
            "GAYMBNI" => Some(("GAYMBBI", [0.0; 3])),
            "GAZMBNI" => Some(("GAZMBBI", [0.0; 3])),
            _ => None,
        };
        if let Some((name, at)) = swapped {
            c.name = name;
            c.location = at;
        }
        let _ = l.push(c);
    }
    l
}

/// The gyro-free layout: single-axis ±500 g accelerometers at the nose (N) and tail (T)
/// stations measuring Y_B and Z_B, and on either side of the body (L, R) at the cg's station
/// measuring Z_B. `nose_x`, `tail_x` are the stations relative to the cg (ft, tail negative),
/// `half_width` the lateral offset of L and R (ft).
pub fn gyro_free_6(nose_x: f32, tail_x: f32, half_width: f32) -> Layout {
    let mut l = Layout::new();
    let h = |n, ax, at| {
        accel(
            n,
            "ADXL001-500",
            0,
            ax,
            at,
            HIGH_G_RANGE,
            HIGH_G_PER_COUNT,
            saturation(HIGH_G_RANGE, HIGH_G_PER_COUNT),
        )
    };
    for c in [
        h("GAYMBNI", Axis::Y, [nose_x, 0.0, 0.0]),
        h("GAZMBNI", Axis::Z, [nose_x, 0.0, 0.0]),
        h("GAYMBTI", Axis::Y, [tail_x, 0.0, 0.0]),
        h("GAZMBTI", Axis::Z, [tail_x, 0.0, 0.0]),
        h("GAZMBLI", Axis::Z, [0.0, -half_width, 0.0]),
        h("GAZMBRI", Axis::Z, [0.0, half_width, 0.0]),
    ] {
        let _ = l.push(c);
    }
    l
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn calibrations_cover_the_reports_ranges() {
        // Concluding Remarks 1 at 1/15 scale: 50 g at the cg, 500 g at the nose, 150 rad/s.
        let l = standard_9([0.9639, 0.0, 0.0067]);
        assert_eq!(l.len(), 9);
        let full = |c: &Channel| c.scale * f32::from(c.saturation);
        assert!(full(&l[0]) >= 200.0 * 0.99 && full(&l[0]) > 50.0);
        assert!(
            full(&l[4]) > 150.0 && (full(&l[4]) - 349.07).abs() < 0.02,
            "{}",
            full(&l[4])
        );
        assert!((full(&l[6]) - 500.0).abs() < 0.03, "{}", full(&l[6]));
        assert!((GYRO_RAD_S_PER_COUNT - 0.013_317).abs() < 1e-5);
        assert_eq!(gyro_free_6(0.96, -0.96, 0.09).len(), 6);
    }
}
