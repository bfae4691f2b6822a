//! Property tests of the Grbl protocol parsers and formatters.

use oxycut_grbl::protocol::{
    format_jog, parse_jog, parse_line, parse_status_report, Accessories, Jog, MachineState,
    Overrides, StatusReport,
};
use proptest::prelude::*;

fn state() -> impl Strategy<Value = MachineState> {
    prop_oneof![
        Just(MachineState::Idle),
        Just(MachineState::Run),
        (0u8..2).prop_map(MachineState::Hold),
        Just(MachineState::Jog),
        Just(MachineState::Alarm),
        (0u8..4).prop_map(MachineState::Door),
        Just(MachineState::Check),
        Just(MachineState::Home),
        Just(MachineState::Sleep),
    ]
}

fn axes() -> impl Strategy<Value = Option<[f64; 3]>> {
    proptest::option::of(
        proptest::array::uniform3(-10_000i32..10_000).prop_map(|a| a.map(|v| f64::from(v) / 8.0)),
    )
}

proptest! {
    #[test]
    fn parsers_never_panic(s in ".{0,200}") {
        let _ = parse_line(&s);
        let _ = parse_status_report(&s);
        let _ = parse_jog(&s);
    }

    #[test]
    fn status_like_strings_never_panic(s in "<[A-Za-z:|0-9.,-]{0,80}>") {
        let _ = parse_line(&s);
    }

    #[test]
    fn jog_round_trip(x in -1000.0f64..1000.0, y in -1000.0f64..1000.0, z in -1000.0f64..1000.0, f in 0.001f64..20_000.0) {
        let jog = Jog { travel_mm: [x, y, z], feed_mm_per_min: f };
        let line = format_jog(&jog);
        prop_assert!(line.len() <= 79);
        let back = parse_jog(&line).unwrap();
        for (a, b) in back.travel_mm.iter().zip(jog.travel_mm) {
            prop_assert!((a - b).abs() <= 0.5e-4 + 1e-9);
        }
        prop_assert!((back.feed_mm_per_min - f).abs() <= 0.5e-4 + 1e-9);
    }

    #[test]
    fn status_round_trip(
        st in state(), mpos in axes(), wco in axes(),
        feed in proptest::option::of(0u16..20_000), spindle in proptest::option::of(0u16..20_000),
        ov in proptest::option::of((10u8..=200, 25u8..=100, 10u8..=200)),
        acc in proptest::array::uniform4(any::<bool>()),
        ln in proptest::option::of(any::<u32>()),
    ) {
        let r = StatusReport {
            state: Some(st),
            machine_position: mpos,
            work_offset: wco,
            feed: feed.map(f64::from),
            spindle_speed: feed.and(spindle).map(f64::from),
            overrides: ov.map(|(feed, rapid, spindle)| Overrides { feed, rapid, spindle }),
            accessories: ov.map(|_| Accessories { spindle_cw: acc[0], spindle_ccw: acc[1], flood: acc[2], mist: acc[3] }),
            line_number: ln,
            ..StatusReport::default()
        };
        let back = parse_status_report(&r.to_line()).unwrap();
        prop_assert_eq!(back, r);
    }
}
