//! The grip-kinematics CSV format (`shaft::grip_kinematics`): units, comments, column
//! order, round trip, and every bad-input rule naming the line and the column.

use golfsim::shaft::grip_kinematics::{GripKinematics, KinematicsError, KinematicsRules};

fn read(text: &str) -> Result<(GripKinematics, Vec<String>), KinematicsError> {
    GripKinematics::from_csv_reader(text.as_bytes(), "grip.csv", &KinematicsRules::default())
}

const GOOD: &str = "# a comment\n\
    t_s,x_m,y_m,z_m,rot_y_deg,rot_x_deg,rot_z_deg\n\
    0.000,0.1,0.2,1.0,0,0,0\n\
    0.001,0.1,0.2,1.0,1,0,0\n\
    0.002,0.1,0.2,1.0,2,0,0\n\
    0.003,0.1,0.2,1.0,3,0,0\n";

#[test]
fn reads_units_comments_and_any_column_order() {
    let (k, w) = read(GOOD).unwrap();
    assert!(w.is_empty());
    assert_eq!(k.times_s.len(), 4);
    assert!((k.euler_yxz_rad[3][0] - 3f64.to_radians()).abs() < 1e-15);
    let text = "rot_z_rad,t_ms,x_mm,y_in,z_m,rot_x_deg,rot_y_deg,note\n\
        0,0,100,1,1,0,0,a\n0,1,100,1,1,0,1,b\n0,2,100,1,1,0,2,c\n0,3,100,1,1,0,3,d\n";
    let (k2, w2) = read(text).unwrap();
    assert_eq!(w2.len(), 1, "{w2:?}");
    assert!((k2.times_s[3] - 0.003).abs() < 1e-15);
    assert!((k2.positions_m[0][0] - 0.1).abs() < 1e-15);
    assert!((k2.positions_m[0][1] - 0.0254).abs() < 1e-15);
    assert!((k2.euler_yxz_rad[2][0] - 2f64.to_radians()).abs() < 1e-15);
}

#[test]
fn write_then_read_round_trips_to_1e_12() {
    let (k, _) = read(GOOD).unwrap();
    let mut buf = Vec::new();
    k.write_csv(&mut buf, &["made by a test"]).unwrap();
    let (back, _) = read(std::str::from_utf8(&buf).unwrap()).unwrap();
    for i in 0..4 {
        assert!((back.times_s[i] - k.times_s[i]).abs() < 1e-12);
        for a in 0..3 {
            assert!((back.euler_yxz_rad[i][a] - k.euler_yxz_rad[i][a]).abs() < 1e-12);
            assert!((back.positions_m[i][a] - k.positions_m[i][a]).abs() < 1e-12);
        }
    }
}

fn error(text: &str) -> String {
    read(text).unwrap_err().to_string()
}

#[test]
fn non_increasing_time_names_line_and_column() {
    let e = error(&GOOD.replace("0.002,", "0.0005,"));
    // Line 1 is the comment, 2 the header: the third data row is line 5.
    assert!(
        e.contains("grip.csv line 5, column t_s = 0.0005: time must increase"),
        "{e}"
    );
}

#[test]
fn a_gap_larger_than_the_maximum_step_names_line_and_column() {
    let e = error(&GOOD.replace("0.003,", "0.020,"));
    assert!(
        e.contains("grip.csv line 6, column t_s = 0.02: a gap of 0.018000 s after line 5"),
        "{e}"
    );
}

#[test]
fn nan_missing_and_text_cells_name_line_and_column() {
    let e = error(&GOOD.replace("0.001,0.1,0.2,1.0,1,0,0", "0.001,0.1,NaN,1.0,1,,0"));
    assert!(
        e.contains("grip.csv line 4, column y_m = NaN: must be finite"),
        "{e}"
    );
    assert!(
        e.contains("grip.csv line 4, column rot_x_deg = (empty): a value is missing"),
        "{e}"
    );
    let e = error(&GOOD.replace("0.002,0.1,0.2,1.0,2,0,0", "0.002,0.1,0.2,1.0,2,0"));
    assert!(
        e.contains("grip.csv line 5, column rot_z_deg = (empty): a value is missing"),
        "{e}"
    );
    let e = error(&GOOD.replace("0.002,0.1", "0.002,abc"));
    assert!(
        e.contains("grip.csv line 5, column x_m = abc: is not a number"),
        "{e}"
    );
}

#[test]
fn too_few_rows_missing_columns_and_wrapped_angles_are_errors() {
    let e =
        error("t_s,x_m,y_m,z_m,rot_y_deg,rot_x_deg,rot_z_deg\n0,0,0,0,0,0,0\n0.001,0,0,0,0,0,0\n");
    assert!(
        e.contains("grip.csv = 2 data rows: at least 4 rows are needed"),
        "{e}"
    );
    let e = error("t_s,x_m,y_m,z_m,yaw_deg,rot_x_deg,rot_z_deg\n");
    assert!(e.contains("missing column(s) rot_y_deg"), "{e}");
    let e = error(&GOOD.replace("0.002,0.1,0.2,1.0,2,0,0", "0.002,0.1,0.2,1.0,2,0,359"));
    assert!(
        e.contains("grip.csv line 5, column rot_z_deg = 359: jumps by 359.0 deg"),
        "{e}"
    );
}

#[test]
fn a_grip_faster_than_50_mps_or_turning_faster_than_300_radps_is_a_unit_mistake_named_by_line() {
    // Millimetres in the _m columns: 100 "m" to 101 "m" in 1 ms is 1000 m/s.
    let mm = GOOD
        .replace("0.1,0.2,1.0", "100,200,1000")
        .replace("0.002,100,200,1000", "0.002,101,200,1000");
    let e = error(&mm);
    assert!(
        e.contains("grip.csv line 5, columns x, y, z = [101.0, 200.0, 1000.0]: the grip moves at 1.0000e3 m/s from line 4 (more than 50 m/s)"),
        "{e}"
    );
    // Degrees in a _rad column: 1 "rad" a millisecond is 1000 rad/s.
    let deg = GOOD.replace("rot_y_deg", "rot_y_rad");
    let e = error(&deg);
    assert!(
        e.contains("grip.csv line 4, columns rot_y, rot_x, rot_z")
            && e.contains(
                "the grip frame turns at 1.0000e3 rad/s from line 3 (more than 300 rad/s)"
            ),
        "{e}"
    );
    // The same motion in its real units is accepted, and the limits are the rules' fields.
    assert!(read(GOOD).is_ok());
    let lax = KinematicsRules {
        max_speed_mps: 2000.0,
        max_rotation_rate_radps: 2000.0,
        max_angle_jump_rad: 2.0,
        ..Default::default()
    };
    assert!(GripKinematics::from_csv_reader(mm.as_bytes(), "grip.csv", &lax).is_ok());
    assert!(GripKinematics::from_csv_reader(deg.as_bytes(), "grip.csv", &lax).is_ok());
}

#[test]
fn from_samples_unwraps_and_drops_repeated_times() {
    let pi = std::f64::consts::PI;
    let k = GripKinematics::from_samples([
        (0.0, [0.0; 3], [pi - 0.1, 0.0, 0.0]),
        (0.001, [0.0; 3], [-pi + 0.1, 0.0, 0.0]),
        (0.001, [0.0; 3], [-pi + 0.1, 0.0, 0.0]),
        (0.002, [0.0; 3], [-pi + 0.3, 0.0, 0.0]),
    ]);
    assert_eq!(k.times_s, vec![0.0, 0.001, 0.002]);
    assert!((k.euler_yxz_rad[1][0] - (pi + 0.1)).abs() < 1e-14);
    assert!((k.euler_yxz_rad[2][0] - (pi + 0.3)).abs() < 1e-14);
}
