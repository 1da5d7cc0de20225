//! Input and output shared by every subcommand: CSV tables whose column names carry units,
//! JSON documents, atomic output files, and progress bars.
//!
//! `-` (or no path) means standard input or output. Every error names the file, the line and
//! the column or key.

mod input;
mod json;
mod output;
mod pose;
mod progress;
mod signals;
mod stream;
mod table_read;
mod table_write;

pub use input::*;
pub use json::*;
pub use output::*;
pub use pose::*;
pub use progress::*;
pub use signals::*;
pub use stream::*;
pub use table_read::*;
pub use table_write::*;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::{Error, Result};
    use crate::units::Quantity;

    #[test]
    fn rates_have_three_significant_digits_in_their_units() {
        assert_eq!(three_digits(0.0), "0");
        assert_eq!(three_digits(0.5), "0.500");
        assert_eq!(three_digits(12_345.0), "12.3k");
        assert_eq!(three_digits(999_600.0), "1.00M");
        assert_eq!(three_digits_binary(0.0), "0 B");
        assert_eq!(three_digits_binary(987.0), "987 B");
        assert_eq!(three_digits_binary(1000.0), "0.977 KiB");
        assert_eq!(three_digits_binary(16.17 * 1048576.0), "16.2 MiB");
    }

    /// Numbers in documents are read to the last bit, as `str::parse` reads them (serde_json's
    /// default parser is one ulp off on some, e.g. the first below).
    #[test]
    fn json_numbers_read_to_the_last_bit() {
        for text in [
            "-1.1641229593076585",
            "0.1",
            "2.2250738585072014e-308",
            "1e23",
            "0.3",
        ] {
            let v: Vec<f64> = parse_json("t.json", &format!("[{text}]")).unwrap();
            assert_eq!(
                v[0].to_bits(),
                text.parse::<f64>().unwrap().to_bits(),
                "{text}"
            );
        }
    }

    fn table(text: &str) -> Result<TableReader> {
        TableReader::from_reader(
            "t.csv".into(),
            Box::new(std::io::Cursor::new(text.to_string())),
        )
    }

    #[test]
    fn reads_values_in_si() {
        let mut t = table("t_s,x_mm,a_deg\n0,1000,180\n").unwrap();
        let x = t.require_quantity("x", Quantity::Length).unwrap();
        let a = t.require_quantity("a", Quantity::Angle).unwrap();
        assert!(t.next_record().unwrap());
        assert_eq!(t.value(&x).unwrap(), 1.0);
        assert!((t.value(&a).unwrap() - std::f64::consts::PI).abs() < 1e-15);
        assert!(!t.next_record().unwrap());
    }

    #[test]
    fn trims_blanks_around_names_and_cells() {
        let mut t = table(" t_s , x_mm\n 0.5 ,\t2000 \n").unwrap();
        assert_eq!(t.headers(), ["t_s", "x_mm"]);
        let x = t.require_quantity("x", Quantity::Length).unwrap();
        assert!(t.next_record().unwrap());
        assert_eq!(t.text(0).unwrap(), "0.5");
        assert_eq!(t.value(&x).unwrap(), 2.0);
    }

    #[test]
    fn row_buffer_sized_for_numbers_never_grows() {
        let mut b = RowBuffer::for_numbers(2, 3);
        let room = b.bytes.capacity();
        for _ in 0..2 {
            for v in [-2.2250738585072014e-308, -1.2345678901234567e-100, f64::MIN] {
                b.number(v);
            }
            b.end_row();
        }
        assert_eq!(b.bytes.capacity(), room);
    }

    #[test]
    fn a_half_turn_is_written_the_same_whatever_the_rounding() {
        use nalgebra::{Quaternion, UnitQuaternion};
        let h = std::f64::consts::FRAC_1_SQRT_2;
        // leg 1's base rotation (180 deg about (0, 1, 1)/sqrt 2), as arithmetic leaves it
        let forms = [
            Quaternion::new(6.9e-17, 1e-17, h, h),
            Quaternion::new(-6.9e-17, -1e-17, -h, -h),
            Quaternion::new(0.0, 0.0, -h, -h),
        ];
        for q in forms {
            let c = canonical_quaternion(&UnitQuaternion::new_unchecked(q));
            assert!(c[2] > 0.0 && c[3] > 0.0, "{c:?}");
        }
        // away from a half turn: w >= 0
        let q = UnitQuaternion::from_euler_angles(0.1, -2.0, 0.3);
        let c = canonical_quaternion(&q);
        let minus = canonical_quaternion(&UnitQuaternion::new_unchecked(-q.into_inner()));
        assert!(c[0] > 0.0);
        assert_eq!(c, minus);
    }

    #[test]
    fn names_the_problem() {
        let e = table("").err().unwrap().to_string();
        assert!(e.contains("empty input"), "{e}");
        let e = table("x_m,x_m\n1,2\n").err().unwrap().to_string();
        assert!(e.contains("duplicate column") && e.contains("'x_m'"), "{e}");
        let t = table("x_furlong\n1\n").unwrap();
        let e = t.quantity("x", Quantity::Length).unwrap_err().to_string();
        assert!(e.contains("unknown unit 'furlong'"), "{e}");
        let t = table("x\n1\n").unwrap();
        let e = t.quantity("x", Quantity::Length).unwrap_err().to_string();
        assert!(e.contains("no unit"), "{e}");
        let mut t = table("x_m\n1\nNaN\n").unwrap();
        let x = t.require_quantity("x", Quantity::Length).unwrap();
        t.next_record().unwrap();
        t.next_record().unwrap();
        let e = t.value(&x).unwrap_err().to_string();
        assert!(e.contains("t.csv, line 3, 'x_m'"), "{e}");
    }

    #[cfg(unix)]
    #[test]
    fn an_input_opened_after_the_output_that_replaces_it_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("both.csv");
        std::fs::write(&path, "x_m\n1\n").unwrap();
        let p = path.to_str().unwrap();
        let out = Output::create(Some(p)).unwrap();
        let e = open_input(Some(p)).err().unwrap();
        assert!(matches!(e, Error::Usage { .. }), "{e}");
        assert!(e.to_string().contains("the same file as the input"), "{e}");
        // once the output is gone, the file is an input like any other
        drop(out);
        assert!(open_input(Some(p)).is_ok());
        let e = Output::create(Some(p)).err().unwrap();
        assert!(matches!(e, Error::Usage { .. }), "{e}");
    }
}
