//! Heat transfer between a chamber's gas and its walls.

use super::ChamberEval;

/// Stefan–Boltzmann constant σ [W/(m² K⁴)].
pub const STEFAN_BOLTZMANN: f64 = 5.670374419e-8;

/// A heat element acting on one chamber.
pub trait HeatElement: Send + Sync + std::fmt::Debug {
    /// Heat rate into the gas \[W\]; `burning` is true from ignition until the cycle ends.
    fn heat_rate(&self, c: &ChamberEval, burning: bool) -> f64;
}

/// Annand's (1963) correlation with radiation (models.md §5; Tian et al. 2009):
///
/// `Q̇ = −A_w [ a (k/B) Re^b (T − T_w) + c σ (T⁴ − T_w⁴) ]` [W, into the gas],
/// `Re = ρ Ū_p B/μ`, `μ = 3.3e-7 T^0.7`, `k = c_p μ/Pr`. The wall area is the head and piston
/// crown plus the liner exposed, `A_w = 2 (π/4) B² + π B V/((π/4) B²)`. The radiation
/// coefficient is `c_burning` (0.576 σ for compression ignition) from ignition to the end of the
/// cycle and `c_other` otherwise (0). \[T\] omitted the area on the radiation term and called σ
/// the Boltzmann constant; both are corrected here.
#[derive(Clone, Debug, PartialEq)]
pub struct AnnandHeatTransfer {
    /// Bore `B` \[m\].
    pub bore: f64,
    /// Annand `a` [-] (0.35–0.8).
    pub a: f64,
    /// Annand `b` [-] (0.7).
    pub b: f64,
    /// Radiation coefficient while burning, as a multiple of σ [-].
    pub c_burning: f64,
    /// Radiation coefficient otherwise, as a multiple of σ [-].
    pub c_other: f64,
    /// Wall temperature `T_w` \[K\].
    pub wall_temperature: f64,
    /// Mean piston speed `Ū_p = 2 S N` [m/s].
    pub mean_piston_speed: f64,
    /// Prandtl number [-].
    pub prandtl: f64,
}

impl AnnandHeatTransfer {
    /// Wall area \[m²\] at gas volume `v` \[m³\].
    pub fn wall_area(&self, v: f64) -> f64 {
        let ab = std::f64::consts::FRAC_PI_4 * self.bore * self.bore;
        2.0 * ab + std::f64::consts::PI * self.bore * v / ab
    }
}

impl HeatElement for AnnandHeatTransfer {
    /// Evaluated with one exponential instead of two powers: `k Re^b = (c_p/Pr) μ^(1−b) (ρ Ū_p
    /// B)^b = (c_p/Pr) exp((1 − b) ln μ + b ln(ρ Ū_p B))` (the same value to round-off).
    fn heat_rate(&self, c: &ChamberEval, burning: bool) -> f64 {
        let t = c.temperature;
        let tw = self.wall_temperature;
        let rho = c.mass / c.volume;
        let flux = rho * self.mean_piston_speed * self.bore;
        let ln_re_part = if self.b == 0.0 {
            0.0
        } else {
            self.b * flux.ln()
        };
        let k_re_b = c.props.cp / self.prandtl
            * ((1.0 - self.b) * super::leakage::ln_viscosity(t) + ln_re_part).exp();
        let conv = self.a / self.bore * k_re_b * (t - tw);
        let cr = if burning {
            self.c_burning
        } else {
            self.c_other
        };
        let rad = cr * STEFAN_BOLTZMANN * (t.powi(4) - tw.powi(4));
        -self.wall_area(c.volume) * (conv + rad)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use freepiston_gas::Props;

    /// The heat-transfer coefficient against a hand calculation of Annand's formula at the
    /// engine's scale (B = 7 mm, Ū_p = 4.7 m/s; models.md §5: Re ≈ 2e3 at BDC, 1.3e3 here at
    /// 400 K and 1 bar), and no heat
    /// flow at the wall temperature.
    #[test]
    fn annand_matches_a_hand_calculation() {
        let h = AnnandHeatTransfer {
            bore: 7e-3,
            a: 0.49,
            b: 0.7,
            c_burning: 0.576,
            c_other: 0.0,
            wall_temperature: 450.0,
            mean_piston_speed: 4.7,
            prandtl: 0.7,
        };
        let v = 0.3e-6;
        let t = 400.0;
        let c = ChamberEval {
            mass: 1.0e5 * v / (287.0 * t),
            volume: v,
            temperature: t,
            pressure: 1.0e5,
            props: Props {
                r: 287.0,
                cp: 1014.0,
                cv: 727.0,
                h: 0.0,
                u: 0.0,
            },
            ..Default::default()
        };
        let mu = 3.3e-7 * t.powf(0.7);
        let re = (1.0e5 / (287.0 * t)) * 4.7 * 7e-3 / mu;
        assert!(re > 1e3 && re < 3e3, "Re = {re}");
        let hc = 0.49 * (1014.0 * mu / 0.7) / 7e-3 * re.powf(0.7);
        let expected = -h.wall_area(v) * hc * (t - 450.0);
        assert!((h.heat_rate(&c, false) / expected - 1.0).abs() < 1e-12);
        let at_wall = ChamberEval {
            temperature: 450.0,
            ..c
        };
        assert_eq!(h.heat_rate(&at_wall, true), 0.0);
    }
}
