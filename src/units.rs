//! Units carried in column names and JSON keys (`x_m`, `theta1_deg`, `v_m_s`).
//!
//! The library computes in SI (m, rad, s); files name the unit of every number as a suffix.

/// The physical quantity a unit measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Quantity {
    /// m, mm, cm.
    Length,
    /// rad, deg.
    Angle,
    /// s, ms, us, ns, min.
    Time,
    /// m/s, mm/s.
    LinearVelocity,
    /// rad/s, deg/s.
    AngularVelocity,
    /// m/s², mm/s².
    LinearAcceleration,
    /// rad/s², deg/s².
    AngularAcceleration,
    /// Image pixels.
    Pixel,
}

impl Quantity {
    /// The quantity's first derivative in time, if it is one this toolkit uses.
    pub fn rate(self) -> Option<Quantity> {
        match self {
            Quantity::Length => Some(Quantity::LinearVelocity),
            Quantity::Angle => Some(Quantity::AngularVelocity),
            Quantity::LinearVelocity => Some(Quantity::LinearAcceleration),
            Quantity::AngularVelocity => Some(Quantity::AngularAcceleration),
            _ => None,
        }
    }

    /// A short human name, for messages.
    pub fn name(self) -> &'static str {
        match self {
            Quantity::Length => "length",
            Quantity::Angle => "angle",
            Quantity::Time => "time",
            Quantity::LinearVelocity => "linear velocity",
            Quantity::AngularVelocity => "angular velocity",
            Quantity::LinearAcceleration => "linear acceleration",
            Quantity::AngularAcceleration => "angular acceleration",
            Quantity::Pixel => "pixels",
        }
    }
}

/// A unit: its suffix in names (without the leading `_`), what it measures and its SI factor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Unit {
    /// Suffix as written in names, e.g. `mm` or `deg_s`.
    pub suffix: &'static str,
    /// The quantity measured.
    pub quantity: Quantity,
    /// Multiply a value in this unit by this to get SI.
    pub to_si: f64,
}

const DEG: f64 = std::f64::consts::PI / 180.0;

/// Every unit the toolkit reads and writes. Longer suffixes first, so that `deg_s` wins over `s`.
pub const UNITS: &[Unit] = &[
    Unit {
        suffix: "deg_s2",
        quantity: Quantity::AngularAcceleration,
        to_si: DEG,
    },
    Unit {
        suffix: "rad_s2",
        quantity: Quantity::AngularAcceleration,
        to_si: 1.0,
    },
    Unit {
        suffix: "mm_s2",
        quantity: Quantity::LinearAcceleration,
        to_si: 1e-3,
    },
    Unit {
        suffix: "m_s2",
        quantity: Quantity::LinearAcceleration,
        to_si: 1.0,
    },
    Unit {
        suffix: "deg_s",
        quantity: Quantity::AngularVelocity,
        to_si: DEG,
    },
    Unit {
        suffix: "rad_s",
        quantity: Quantity::AngularVelocity,
        to_si: 1.0,
    },
    Unit {
        suffix: "mm_s",
        quantity: Quantity::LinearVelocity,
        to_si: 1e-3,
    },
    Unit {
        suffix: "m_s",
        quantity: Quantity::LinearVelocity,
        to_si: 1.0,
    },
    Unit {
        suffix: "deg",
        quantity: Quantity::Angle,
        to_si: DEG,
    },
    Unit {
        suffix: "rad",
        quantity: Quantity::Angle,
        to_si: 1.0,
    },
    Unit {
        suffix: "mm",
        quantity: Quantity::Length,
        to_si: 1e-3,
    },
    Unit {
        suffix: "cm",
        quantity: Quantity::Length,
        to_si: 1e-2,
    },
    Unit {
        suffix: "min",
        quantity: Quantity::Time,
        to_si: 60.0,
    },
    Unit {
        suffix: "ms",
        quantity: Quantity::Time,
        to_si: 1e-3,
    },
    Unit {
        suffix: "us",
        quantity: Quantity::Time,
        to_si: 1e-6,
    },
    Unit {
        suffix: "ns",
        quantity: Quantity::Time,
        to_si: 1e-9,
    },
    Unit {
        suffix: "px",
        quantity: Quantity::Pixel,
        to_si: 1.0,
    },
    Unit {
        suffix: "m",
        quantity: Quantity::Length,
        to_si: 1.0,
    },
    Unit {
        suffix: "s",
        quantity: Quantity::Time,
        to_si: 1.0,
    },
];

/// Looks a unit up by its suffix (`"mm"`, `"deg_s"`).
pub fn unit(suffix: &str) -> Option<Unit> {
    UNITS.iter().copied().find(|u| u.suffix == suffix)
}

/// Splits `name_unit` into the bare name and its unit: `leg1.theta1_deg_s` -> (`leg1.theta1`, deg/s).
/// Returns `None` when the name carries no known unit.
pub fn split(name: &str) -> Option<(&str, Unit)> {
    UNITS.iter().copied().find_map(|u| {
        let base = name.strip_suffix(u.suffix)?.strip_suffix('_')?;
        (!base.is_empty()).then_some((base, u))
    })
}

/// The SI unit of a quantity, as the toolkit writes it by default (angles in degrees).
pub fn default_unit(quantity: Quantity) -> Unit {
    let suffix = match quantity {
        Quantity::Length => "m",
        Quantity::Angle => "deg",
        Quantity::Time => "s",
        Quantity::LinearVelocity => "m_s",
        Quantity::AngularVelocity => "deg_s",
        Quantity::LinearAcceleration => "m_s2",
        Quantity::AngularAcceleration => "deg_s2",
        Quantity::Pixel => "px",
    };
    unit(suffix).expect("default units are in the table")
}

/// Degrees to radians.
pub fn deg(v: f64) -> f64 {
    v * DEG
}

/// Radians to degrees.
pub fn to_deg(v: f64) -> f64 {
    v / DEG
}

/// Sine and cosine of `a` (rad), exact at multiples of 90 deg: a sine or cosine below 1e-15,
/// the rounding of the angle in radians, is 0 and the other is +-1 (as for link twists).
pub fn sin_cos_exact(a: f64) -> (f64, f64) {
    const ROUNDING: f64 = 1e-15;
    let (s, c) = a.sin_cos();
    if s.abs() < ROUNDING {
        (0.0, c.signum())
    } else if c.abs() < ROUNDING {
        (s.signum(), 0.0)
    } else {
        (s, c)
    }
}

/// Wraps an angle to (-pi, pi].
pub fn wrap_pi(a: f64) -> f64 {
    let two_pi = std::f64::consts::TAU;
    let mut r = a.rem_euclid(two_pi);
    if r > std::f64::consts::PI {
        r -= two_pi;
    }
    r
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splits_longest_suffix() {
        let (b, u) = split("leg1.theta1_deg_s").unwrap();
        assert_eq!(b, "leg1.theta1");
        assert_eq!(u.quantity, Quantity::AngularVelocity);
        let (b, u) = split("t_s").unwrap();
        assert_eq!((b, u.suffix), ("t", "s"));
        let (b, u) = split("x_mm").unwrap();
        assert_eq!((b, u.to_si), ("x", 1e-3));
        assert!(split("qw").is_none());
        assert!(split("_m").is_none());
    }

    #[test]
    fn wraps_to_half_open_interval() {
        use std::f64::consts::PI;
        assert!((wrap_pi(3.0 * PI) - PI).abs() < 1e-12);
        assert!((wrap_pi(-PI) - PI).abs() < 1e-12);
        assert!((wrap_pi(0.5) - 0.5).abs() < 1e-15);
    }
}
