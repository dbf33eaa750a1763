//! Closed forms of the Vanderbilt free piston compressor (FPC).
//!
//! Source: Riofrio & Barth, "A free piston compressor as a pneumatic mobile robot power supply:
//! design, characterization and experimental operation", Int. J. Fluid Power 8(1), 2007,
//! pp. 17–28 (\[R\]), building on Barth & Riofrio, ASME IMECE 2004. The equation numbers are
//! \[R\]'s. The OCR'd text is garbled; the forms here are the corrected ones of `models.md` §10
//! and §13 (Eq. 1 exponent γ_e, Eq. 2 `P_e0`, Eq. 4b de-duplicated, Eq. 6 `V_c0`, Eq. 8 `R_air`,
//! Eq. 9 `V_e0/V_c0`, Eq. 10 with its fraction bar restored).
//!
//! The cycle: a pre-mixed charge of mass `m_e0` at `P_e0`, `T_AFT` in the combustion volume
//! `V_e0` expands adiabatically against the purely inertial free piston down to `P_atm` (Eq. 1),
//! the piston's kinetic energy then compresses atmospheric air of volume `V_c0` adiabatically
//! until it reaches the reservoir pressure `P_s` (Eq. 4a) and pushes it into the reservoir at
//! constant pressure (Eq. 4b). The delivered air cools to `T_amb` and its capacity for adiabatic
//! work is the stored energy (Eq. 5). Part of the reservoir air is re-invested in the next charge
//! (Eq. 8).
//!
//! Notation (as in `models.md` §10):
//!
//! - `x ≡ (P_s/P_atm)^((γ−1)/γ)` — [`x_ratio`];
//! - `C_e ≡ γ_e (P_atm/P_e0)^((γ_e−1)/γ_e) − 1 + (1−γ_e) P_atm/P_e0` — [`c_e`];
//! - `k ≡ AFR/(AFR+1)`, the air mass fraction of the charge; \[R\] uses 15.63/16.63
//!   ([`K_RIOFRIO`]).
//!
//! Units: SI throughout (Pa, m³, K, J, J/kg, J/(kg K), kg). Sign convention: work done *by the
//! gas on the piston* is positive, so Eqs 4a and 4b return negative numbers; functions that
//! return magnitudes say so.

use serde::{Deserialize, Serialize};

use crate::error::{check_finite, check_greater, check_result, AnalysisError};

/// Propane–air stoichiometric air/fuel mass ratio used in \[R\]'s Eqs 3, 8 and 10 [-].
///
/// \[R\] §5.2 quotes 15.67 instead; `models.md` §12 gets 15.67 with dry air and 15.57 with
/// "O₂ + 3.76 N₂". The difference is within rounding.
pub const AFR_RIOFRIO: f64 = 15.63;

/// Air mass fraction of the charge `k = AFR/(AFR+1) = 15.63/16.63` used in Eqs 8 and 10 [-].
pub const K_RIOFRIO: f64 = 15.63 / 16.63;

/// Lower heating value of propane [J/kg], \[R\] Eq. 3 (and `models.md` §12 from NASA-7).
pub const LHV_PROPANE: f64 = 46.35e6;

/// Air mass fraction of a charge with air/fuel mass ratio `afr`: `k = AFR/(AFR+1)` [-].
pub fn k_from_afr(afr: f64) -> f64 {
    afr / (afr + 1.0)
}

/// Compressor temperature ratio symbol `x = (P_s/P_atm)^((γ−1)/γ)` [-] (`models.md` §10).
///
/// `ps` reservoir (delivery) pressure \[Pa\], `patm` ambient pressure \[Pa\], `gamma` ratio of
/// specific heats of air [-]. `x` is the temperature ratio `T_ci/T_amb` of an adiabatic
/// compression from `P_atm` to `P_s`.
pub fn x_ratio(ps: f64, patm: f64, gamma: f64) -> f64 {
    (ps / patm).powf((gamma - 1.0) / gamma)
}

/// Expansion symbol `C_e = γ_e (P_atm/P_e0)^((γ_e−1)/γ_e) − 1 + (1−γ_e) P_atm/P_e0` [-]
/// (`models.md` §10).
///
/// `pe0` initial combustion pressure \[Pa\], `patm` ambient pressure \[Pa\], `gamma_e` ratio of
/// specific heats of the combustion products [-]. `C_e < 0` for `pe0 > patm`, so
/// `C_e/(1−γ_e) > 0` is the full-expansion work per unit `P_e0 V_e0`.
pub fn c_e(pe0: f64, patm: f64, gamma_e: f64) -> f64 {
    let pr = patm / pe0;
    gamma_e * pr.powf((gamma_e - 1.0) / gamma_e) - 1.0 + (1.0 - gamma_e) * pr
}

/// Eq. 1: work done on the inertial load by an adiabatic expansion from `ve0` to `vef` \[J\].
///
/// ```text
/// W_e = P_e0 V_e0^γ_e/(1−γ_e) · (V_ef^(1−γ_e) − V_e0^(1−γ_e)) − P_atm (V_ef − V_e0)
/// ```
///
/// The OCR's exponent "y_e" is γ_e. The `P_atm` term is the work against the atmosphere on the
/// back of the piston. `pe0` \[Pa\], `ve0`, `vef` \[m³\], `gamma_e` [-], `patm` \[Pa\]. With friction
/// neglected this is the piston's kinetic energy at `vef`; it is largest at full expansion,
/// [`full_expansion_volume`].
pub fn expansion_work(pe0: f64, ve0: f64, vef: f64, gamma_e: f64, patm: f64) -> f64 {
    let a = 1.0 - gamma_e;
    pe0 * ve0.powf(gamma_e) / a * (vef.powf(a) - ve0.powf(a)) - patm * (vef - ve0)
}

/// Volume at which the adiabatic expansion of Eq. 1 reaches `P_atm` \[m³\]:
/// `V_ef = V_e0 (P_e0/P_atm)^(1/γ_e)`.
///
/// `pe0` \[Pa\], `ve0` \[m³\], `gamma_e` [-], `patm` \[Pa\]. At the design point (3548 kPa,
/// γ_e = 1.249) the expansion ratio `V_ef/V_e0` is 17.24.
pub fn full_expansion_volume(pe0: f64, ve0: f64, gamma_e: f64, patm: f64) -> f64 {
    ve0 * (pe0 / patm).powf(1.0 / gamma_e)
}

/// Eq. 1 at full expansion to `P_atm`, closed form (`models.md` §10) \[J\]:
///
/// ```text
/// W_e = P_e0 V_e0 · C_e/(1−γ_e)
/// ```
///
/// `pe0` \[Pa\], `ve0` \[m³\], `gamma_e` [-], `patm` \[Pa\]. Equals
/// [`expansion_work`]`(pe0, ve0, `[`full_expansion_volume`]`(..), ..)` to round-off.
pub fn expansion_work_full(pe0: f64, ve0: f64, gamma_e: f64, patm: f64) -> f64 {
    pe0 * ve0 * c_e(pe0, patm, gamma_e) / (1.0 - gamma_e)
}

/// Mass of the combustion charge from the ideal-gas law, `m_e0 = P_e0 V_e0/(R_e T_AFT)` \[kg\].
///
/// `pe0` \[Pa\], `ve0` \[m³\], `r_e` gas constant of the products [J/(kg K)], `t_aft` adiabatic
/// flame temperature \[K\].
pub fn charge_mass(pe0: f64, ve0: f64, r_e: f64, t_aft: f64) -> f64 {
    pe0 * ve0 / (r_e * t_aft)
}

/// Eq. 2: efficiency from the chemical energy of the charge to the piston's kinetic energy at
/// full expansion, `η_KE = W_e/(m_e0 e)` [-]:
///
/// ```text
/// η_KE = (R_e T_AFT/e) · C_e/(1−γ_e)
/// ```
///
/// with `m_e0 = P_e0 V_e0/(R_e T_AFT)`. Multiplying the bracket by `P_e0` gives \[R\]'s printed
/// form, whose "P_e^(1/γ_e)" reads `P_e0^(1/γ_e)`. `pe0`, `patm` \[Pa\], `gamma_e` [-], `r_e`
/// [J/(kg K)], `t_aft` \[K\], `e` specific energy of the mixture [J/kg] (Eq. 3).
pub fn eta_ke(pe0: f64, patm: f64, gamma_e: f64, r_e: f64, t_aft: f64, e: f64) -> f64 {
    r_e * t_aft / e * c_e(pe0, patm, gamma_e) / (1.0 - gamma_e)
}

/// Eq. 3: chemical energy per kg of fuel/air mixture, `e = LHV/(AFR+1)` [J/kg].
///
/// `lhv` [J/kg fuel], `afr` air/fuel mass ratio [-]. For propane, 46.35 MJ/kg / 16.63 =
/// 2787.1 kJ/kg.
pub fn specific_energy_of_mixture(lhv: f64, afr: f64) -> f64 {
    lhv / (afr + 1.0)
}

/// Compressor volume at which the adiabatic compression of Eq. 4a reaches `P_s` \[m³\]:
/// `V_ci = V_c0 (P_atm/P_s)^(1/γ)`.
///
/// `vc0` initial compressor volume at `patm` \[m³\], `ps`, `patm` \[Pa\], `gamma` [-].
pub fn delivery_start_volume(vc0: f64, ps: f64, patm: f64, gamma: f64) -> f64 {
    vc0 * (patm / ps).powf(1.0 / gamma)
}

/// Eq. 4a: work done by the air during the adiabatic compression from `vc0` to `vci`, with
/// `P_atm` on the back of the piston \[J\] (negative for compression):
///
/// ```text
/// W_c1 = P_atm V_c0^γ/(1−γ) · (V_ci^(1−γ) − V_c0^(1−γ)) − P_atm (V_ci − V_c0)
/// ```
///
/// `patm` \[Pa\], `vc0`, `vci` \[m³\], `gamma` [-].
pub fn compression_work_adiabatic(patm: f64, vc0: f64, vci: f64, gamma: f64) -> f64 {
    let a = 1.0 - gamma;
    patm * vc0.powf(gamma) / a * (vci.powf(a) - vc0.powf(a)) - patm * (vci - vc0)
}

/// Eq. 4b (the OCR prints a garbled duplicate): work done by the air during the isobaric
/// delivery into the reservoir \[J\] (negative):
///
/// ```text
/// W_c2 = (P_s − P_atm)(V_cf − V_ci)
/// ```
///
/// \[R\] takes `V_cf ≈ 0` (no dead volume). `ps`, `patm` \[Pa\], `vci`, `vcf` \[m³\].
pub fn delivery_work(ps: f64, patm: f64, vci: f64, vcf: f64) -> f64 {
    (ps - patm) * (vcf - vci)
}

/// Magnitude of the compression plus delivery work, `|W_c1 + W_c2|` of Eqs 4a/4b with `V_ci`
/// from [`delivery_start_volume`] and `V_cf = 0` (`models.md` §10) \[J\]:
///
/// ```text
/// |W_c| = γ/(γ−1) · P_atm V_c0 · (x − 1)
/// ```
///
/// This is the enthalpy rise of the pumped air, i.e. the numerator of Eq. 9.
/// `patm`, `ps` \[Pa\], `vc0` \[m³\], `gamma` [-].
pub fn compression_and_delivery_work(patm: f64, vc0: f64, ps: f64, gamma: f64) -> f64 {
    gamma / (gamma - 1.0) * patm * vc0 * (x_ratio(ps, patm, gamma) - 1.0)
}

/// Eq. 5: stored pneumatic energy of air occupying `v` at pressure `p` and ambient
/// temperature, taken as its capacity for closed-system adiabatic expansion work down to
/// `patm` \[J\]:
///
/// ```text
/// E = p V/(1−γ) · [ (p/p_atm)^((1−γ)/γ) − 1 ]
/// ```
///
/// \[R\] writes it for the delivered charge (`p = P_s`, `V = V_f`, Eq. 6); `models.md` §9 notes it
/// is a gross closed-system work (no `−p_atm ΔV` term), so η_PE never exceeds 1/γ. `p`, `patm`
/// \[Pa\], `v` \[m³\], `gamma` [-].
pub fn stored_energy(p: f64, v: f64, patm: f64, gamma: f64) -> f64 {
    p * v / (1.0 - gamma) * ((p / patm).powf((1.0 - gamma) / gamma) - 1.0)
}

/// Eq. 6: volume of the delivered charge once it has cooled to `T_amb` in the reservoir,
/// `V_f = (P_atm/P_s) V_c0` \[m³\] (the OCR's "V_co" is `V_c0`).
pub fn stored_volume(patm: f64, vc0: f64, ps: f64) -> f64 {
    patm / ps * vc0
}

/// Eqs 5 and 6 combined: stored energy of the air pumped from `V_c0` at `P_atm`, `T_amb` into a
/// reservoir at `P_s` \[J\] (`models.md` §10):
///
/// ```text
/// E_stored = P_atm V_c0/(γ−1) · (1 − 1/x)
/// ```
pub fn stored_energy_of_charge(patm: f64, vc0: f64, ps: f64, gamma: f64) -> f64 {
    patm * vc0 / (gamma - 1.0) * (1.0 - 1.0 / x_ratio(ps, patm, gamma))
}

/// Change of the Eq. 5 stored energy of a fixed-volume reservoir between two pressures \[J\]:
/// `E(p_to, V) − E(p_from, V)`.
///
/// `models.md` §9: evaluate Eq. 5 on the *whole* reservoir, as \[R\] does; this is not Eq. 5 of
/// the added mass (the existing contents are re-compressed). For \[R\]'s shot (1.866e-4 m³,
/// 222.75 → 235 kPa) this is 2.48337 J with γ = 1.4 and P_atm = 101.0 kPa (the numbers \[R\]
/// used), 2.4855 J with γ = 1.398 and 101.325 kPa. `volume` \[m³\], pressures \[Pa\], `gamma` [-].
pub fn reservoir_energy_change(volume: f64, p_from: f64, p_to: f64, patm: f64, gamma: f64) -> f64 {
    stored_energy(p_to, volume, patm, gamma) - stored_energy(p_from, volume, patm, gamma)
}

/// Tian et al.'s stored-energy measure, `E_T = (p − p_atm)/p · m R T_atm` \[J\] (`models.md` §9).
///
/// The isobaric work of a "non-expansive" actuator, `(p − p_atm) V`, for mass `m` \[kg\] at `p`
/// \[Pa\] cooled to `t_atm` \[K\]; `r` gas constant [J/(kg K)], `patm` \[Pa\]. It is a different
/// quantity from Eq. 5; see [`crate::tian::StoredEnergyMetric`].
pub fn tian_stored_energy(p: f64, m: f64, r: f64, t_atm: f64, patm: f64) -> f64 {
    crate::tian::stored_energy_tian(p, m, r, t_atm, patm)
}

/// Eqs 5–7: efficiency from kinetic energy of the piston to stored pneumatic energy,
/// `η_PE = E_stored/|W_c|` [-] (`models.md` §10):
///
/// ```text
/// η_PE = (1/γ) (P_atm/P_s)^((γ−1)/γ)
/// ```
///
/// Always below 1/γ: Eq. 5 is a closed-system measure while the pumping work is an enthalpy
/// measure. 0.4208 at P_s = 653 kPa with γ = 1.398 (0.4194 with γ = 1.4).
pub fn eta_pe(ps: f64, patm: f64, gamma: f64) -> f64 {
    (patm / ps).powf((gamma - 1.0) / gamma) / gamma
}

/// Eq. 8: mass-investment efficiency, the fraction of pumped air not re-invested in the next
/// charge, `η_invest = (m_c − k m_e0)/m_c` [-]:
///
/// ```text
/// η_invest = 1 − k · P_e0 V_e0 R_air T_amb / (P_atm V_c0 R_e T_AFT)
/// ```
///
/// with `m_c = P_atm V_c0/(R_air T_amb)` and `m_e0 = P_e0 V_e0/(R_e T_AFT)`; the printed
/// numerator's "R" is `R_air`. `k` is the air mass fraction of the charge, AFR/(AFR+1)
/// ([`K_RIOFRIO`] = 15.63/16.63 in \[R\]). Pressures \[Pa\], volumes \[m³\], gas constants
/// [J/(kg K)], temperatures \[K\].
#[allow(clippy::too_many_arguments)] // mirrors the printed equation term by term
pub fn eta_invest(
    pe0: f64,
    ve0: f64,
    patm: f64,
    vc0: f64,
    r_air: f64,
    t_amb: f64,
    r_e: f64,
    t_aft: f64,
    k: f64,
) -> f64 {
    1.0 - k * pe0 * ve0 * r_air * t_amb / (patm * vc0 * r_e * t_aft)
}

/// Eq. 9: the volume ratio `V_e0/V_c0` that matches the full-expansion work (Eq. 1) to the
/// compression plus delivery work (Eqs 4a/4b), so the piston arrives with no speed [-]:
///
/// ```text
/// V_e0/V_c0 = [γ P_atm/(γ−1) · (x − 1)] / [P_e0 C_e/(1−γ_e)]
/// ```
///
/// (The print's "V_e0/V_e0" is `V_e0/V_c0`.) 0.04454 at the design point (3548 kPa, 653 kPa,
/// γ = 1.398, γ_e = 1.249). Note: `V_c0` is the *actual* initial compressor volume; using
/// `A_c l_c` instead leaves the piston with a large leftover speed (`models.md` §10).
pub fn matched_volume_ratio(pe0: f64, ps: f64, patm: f64, gamma: f64, gamma_e: f64) -> f64 {
    let compressor = gamma * patm / (gamma - 1.0) * (x_ratio(ps, patm, gamma) - 1.0);
    let engine = pe0 * c_e(pe0, patm, gamma_e) / (1.0 - gamma_e);
    compressor / engine
}

/// Eq. 10: overall system efficiency, the product η_KE·η_PE·η_invest of Eqs 2, 7 and 8 under
/// the matching condition Eq. 9, in clean closed form (`models.md` §10) [-]:
///
/// ```text
/// η_sys = (1/(γ e)) (P_atm/P_s)^((γ−1)/γ) · [ R_e T_AFT · C_e/(1−γ_e)
///                                              − k R_air T_amb · γ (x − 1)/(γ − 1) ]
/// ```
///
/// \[R\]'s appendix prints the same expression with the fraction bar lost in OCR. Pressures
/// \[Pa\], γ's [-], gas constants [J/(kg K)], temperatures \[K\], `e` [J/kg mixture] (Eq. 3),
/// `k` = AFR/(AFR+1). 13.1–17.3 % at the design point for T_AFT = 2300–2903 K.
#[allow(clippy::too_many_arguments)] // one argument per symbol of the closed form
pub fn eta_sys_closed_form(
    pe0: f64,
    ps: f64,
    patm: f64,
    gamma: f64,
    gamma_e: f64,
    r_e: f64,
    t_aft: f64,
    r_air: f64,
    t_amb: f64,
    e: f64,
    k: f64,
) -> f64 {
    let x = x_ratio(ps, patm, gamma);
    let engine = r_e * t_aft * c_e(pe0, patm, gamma_e) / (1.0 - gamma_e);
    let invested = k * r_air * t_amb * gamma * (x - 1.0) / (gamma - 1.0);
    (patm / ps).powf((gamma - 1.0) / gamma) / (gamma * e) * (engine - invested)
}

/// Eq. 20: minimum injection pressure of the fresh mixture that gives `P_e0` after combustion
/// at constant volume \[Pa\]:
///
/// ```text
/// P_inj = (R_mix T_inj / (R_e T_AFT)) · P_e0
/// ```
///
/// `pe0` \[Pa\], `r_mix` gas constant of the unburnt mixture [J/(kg K)] (282.2 for stoichiometric
/// propane–air), `t_inj` mixture temperature after injection \[K\], `r_e` [J/(kg K)], `t_aft` \[K\].
/// ≈ 350 kPa at the design point with T_inj = 298 K, T_AFT = 2903 K.
pub fn injection_pressure(pe0: f64, r_mix: f64, t_inj: f64, r_e: f64, t_aft: f64) -> f64 {
    r_mix * t_inj / (r_e * t_aft) * pe0
}

/// Eq. 23 (from Eqs 21, 22): mass injected into `V_e0` by adiabatically compressing mixture
/// from the line at `P_atm`, `T_room` to `P_inj` \[kg\]:
///
/// ```text
/// m_e0 = P_atm V_e0 / (R_mix T_room) · (P_inj/P_atm)^(1/γ_mix)
/// ```
///
/// (Eq. 21's "ν_mix" is γ_mix; `T_room` is `T_amb`.) `patm`, `p_inj` \[Pa\], `ve0` \[m³\], `r_mix`
/// [J/(kg K)], `t_room` \[K\], `gamma_mix` [-] (1.366 in \[R\]).
pub fn injected_mass(
    patm: f64,
    ve0: f64,
    r_mix: f64,
    t_room: f64,
    p_inj: f64,
    gamma_mix: f64,
) -> f64 {
    patm * ve0 / (r_mix * t_room) * (p_inj / patm).powf(1.0 / gamma_mix)
}

/// Inverse of Eq. 23: injection pressure that puts the mass `m_e0` into `V_e0` \[Pa\]:
/// `P_inj = P_atm · (m_e0 R_mix T_room/(P_atm V_e0))^γ_mix`.
///
/// For \[R\]'s shot (m_e0 = 1.750e-5 kg in 6.4 mL at 295 K) this is ≈ 306 kPa abs.
pub fn injection_pressure_for_mass(
    patm: f64,
    ve0: f64,
    r_mix: f64,
    t_room: f64,
    m_e0: f64,
    gamma_mix: f64,
) -> f64 {
    patm * (m_e0 * r_mix * t_room / (patm * ve0)).powf(gamma_mix)
}

/// Eq. 21 with the ideal-gas law: temperature of the mixture after adiabatic injection,
/// `T_inj = T_room (P_inj/P_atm)^((γ_mix−1)/γ_mix)` \[K\] (≈ 397 K for \[R\]'s shot).
pub fn injection_temperature(t_room: f64, p_inj: f64, patm: f64, gamma_mix: f64) -> f64 {
    t_room * (p_inj / patm).powf((gamma_mix - 1.0) / gamma_mix)
}

/// Eq. 24: conversion efficiency from the fuel's chemical energy to stored pneumatic energy,
/// `η_total = E_stored/(m_fuel LHV)` [-].
///
/// `energy_stored` \[J\] (e.g. [`reservoir_energy_change`]), `fuel_mass` \[kg\], `lhv` [J/kg].
/// The print's layout is broken; read it as 0.00248337 kJ ÷ (46 350 kJ/kg × 1.05e-6 kg) =
/// 5.103 %.
pub fn eta_total(energy_stored: f64, fuel_mass: f64, lhv: f64) -> f64 {
    energy_stored / (fuel_mass * lhv)
}

/// Eq. 25 (Eq. 8 in masses): `η_invest = (m_c − k m_e0)/m_c` [-].
///
/// `m_c` air delivered to the reservoir \[kg\], `m_e0` mass of the next charge \[kg\], `k` its air
/// mass fraction AFR/(AFR+1). \[R\]'s shot: m_c = 2.69e-5 kg, k m_e0 = 1.645e-5 kg → 38.85 %.
pub fn eta_invest_from_masses(m_c: f64, m_e0: f64, k: f64) -> f64 {
    (m_c - k * m_e0) / m_c
}

/// \[R\] Table 1: controlled delivered mechanical work per kg of source material [J/kg], the
/// product `source_energy_density · conversion_eff · actuation_eff`.
///
/// Batteries 180 kJ/kg × 1.0 × 0.5 = 90 kJ/kg; FPC theory 46 350 × 0.052 × 0.3 = 723 kJ/kg
/// (the paper prints 725, a typo); FPC experiment 46 350 × 0.0199 × 0.3 = 277 kJ/kg.
pub fn delivered_work_density(
    source_energy_density: f64,
    conversion_eff: f64,
    actuation_eff: f64,
) -> f64 {
    source_energy_density * conversion_eff * actuation_eff
}

fn default_k() -> f64 {
    K_RIOFRIO
}

/// A free piston compressor operating point for the closed-form analysis of Eqs 1–10 and 20.
///
/// [`Default`] gives \[R\]'s design point (`models.md` §10): P_e0 = 3548 kPa, P_s = 653 kPa,
/// P_atm = 101.325 kPa, T_amb = 298 K, γ = 1.398, γ_e = 1.249, R_air = 287.0, R_e = 293.6,
/// R_mix = 282.2 J/(kg K), T_AFT = 2903 K (constant-volume, no dissociation, from 298 K),
/// e = 46.35 MJ/kg / 16.63, k = 15.63/16.63. In (de)serialised form `k` may be omitted and
/// defaults to 15.63/16.63.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FpcDesign {
    /// Initial combustion pressure `P_e0` after constant-volume combustion \[Pa\].
    pub pe0: f64,
    /// Reservoir (delivery) pressure `P_s` \[Pa\].
    pub ps: f64,
    /// Ambient pressure `P_atm` \[Pa\].
    pub patm: f64,
    /// Ambient temperature `T_amb` \[K\]; also the injection temperature used for `p_inj`.
    pub t_amb: f64,
    /// Ratio of specific heats of the pumped air γ [-].
    pub gamma: f64,
    /// Ratio of specific heats of the combustion products γ_e [-].
    pub gamma_e: f64,
    /// Gas constant of air `R_air` [J/(kg K)].
    pub r_air: f64,
    /// Gas constant of the combustion products `R_e` [J/(kg K)].
    pub r_e: f64,
    /// Gas constant of the unburnt fuel/air mixture `R_mix` [J/(kg K)] (Eq. 20).
    pub r_mix: f64,
    /// Adiabatic flame temperature `T_AFT` \[K\] (\[R\] does not state it; 2300–2903 K bracket it).
    pub t_aft: f64,
    /// Chemical energy per kg of mixture `e` [J/kg] (Eq. 3).
    pub e: f64,
    /// Air mass fraction of the charge `k = AFR/(AFR+1)` [-] (Eqs 8, 10).
    #[serde(default = "default_k")]
    pub k: f64,
}

impl Default for FpcDesign {
    fn default() -> Self {
        Self {
            pe0: 3548e3,
            ps: 653e3,
            patm: 101.325e3,
            t_amb: 298.0,
            gamma: 1.398,
            gamma_e: 1.249,
            r_air: 287.0,
            r_e: 293.6,
            r_mix: 282.2,
            t_aft: 2903.0,
            e: specific_energy_of_mixture(LHV_PROPANE, AFR_RIOFRIO),
            k: K_RIOFRIO,
        }
    }
}

/// Results of [`FpcDesign::analyze`]. All efficiencies are fractions (not %).
///
/// Serialises with the keys `eta_ke`, `eta_pe`, `eta_invest`, `eta_sys`, `volume_ratio`,
/// `p_inj` and the extra keys below (field names as written).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FpcAnalysis {
    /// Eq. 2: chemical energy of the charge → piston kinetic energy [-].
    pub eta_ke: f64,
    /// Eqs 5–7: piston kinetic energy → stored pneumatic energy [-].
    pub eta_pe: f64,
    /// Eq. 8 under Eq. 9: fraction of pumped air not re-invested [-].
    pub eta_invest: f64,
    /// Eq. 10: overall system efficiency η_KE·η_PE·η_invest [-].
    pub eta_sys: f64,
    /// Eq. 9: matched volume ratio `V_e0/V_c0` [-].
    pub volume_ratio: f64,
    /// Eq. 20 with `T_inj = T_amb`: minimum injection pressure \[Pa\].
    pub p_inj: f64,
    /// η_KE·η_PE: chemical energy → stored energy before re-investment, the theoretical
    /// counterpart of Eq. 24 [-].
    pub eta_conversion: f64,
    /// Full-expansion volume ratio `V_ef/V_e0` [-] (17.24 at the design point).
    pub expansion_ratio: f64,
    /// Full-expansion work per unit initial combustion volume, `W_e/V_e0 = P_e0 C_e/(1−γ_e)`
    /// [J/m³].
    pub work_per_ve0: f64,
    /// Compression plus delivery work per unit initial compressor volume,
    /// `|W_c|/V_c0 = γ/(γ−1) P_atm (x−1)` [J/m³].
    pub compression_work_per_vc0: f64,
    /// Stored energy per unit initial compressor volume, `P_atm/(γ−1)(1−1/x)` [J/m³].
    pub stored_energy_per_vc0: f64,
    /// `V_ci/V_c0 = (P_atm/P_s)^(1/γ)`: fraction of the compressor volume left when delivery
    /// starts [-].
    pub delivery_start_ratio: f64,
    /// Density of the charge after combustion, `m_e0/V_e0 = P_e0/(R_e T_AFT)` [kg/m³].
    pub charge_density: f64,
    /// The symbol `C_e` [-].
    pub c_e: f64,
    /// The symbol `x = (P_s/P_atm)^((γ−1)/γ)` [-].
    pub x: f64,
}

impl FpcDesign {
    const MODEL: &'static str = "FpcDesign";

    /// Checks every field: all finite; `patm > 0`, `pe0 > patm`, `ps > patm`; `gamma`,
    /// `gamma_e > 1`; `t_amb`, `t_aft > 0`; gas constants and `e > 0`; `0 ≤ k < 1`.
    ///
    /// The error names the field, its value and the allowed range.
    pub fn validate(&self) -> Result<(), AnalysisError> {
        let m = Self::MODEL;
        let fields: [(&'static str, f64); 12] = [
            ("pe0", self.pe0),
            ("ps", self.ps),
            ("patm", self.patm),
            ("t_amb", self.t_amb),
            ("gamma", self.gamma),
            ("gamma_e", self.gamma_e),
            ("r_air", self.r_air),
            ("r_e", self.r_e),
            ("r_mix", self.r_mix),
            ("t_aft", self.t_aft),
            ("e", self.e),
            ("k", self.k),
        ];
        for (name, value) in fields {
            check_finite(m, name, value)?;
        }
        check_greater(m, "patm", self.patm, "Pa", 0.0, || "> 0 Pa".into())?;
        let patm = self.patm;
        check_greater(m, "pe0", self.pe0, "Pa", patm, || {
            format!("> patm = {patm} Pa")
        })?;
        check_greater(m, "ps", self.ps, "Pa", patm, || {
            format!("> patm = {patm} Pa")
        })?;
        check_greater(m, "t_amb", self.t_amb, "K", 0.0, || "> 0 K".into())?;
        check_greater(m, "gamma", self.gamma, "-", 1.0, || "> 1".into())?;
        check_greater(m, "gamma_e", self.gamma_e, "-", 1.0, || "> 1".into())?;
        check_greater(m, "r_air", self.r_air, "J/(kg K)", 0.0, || {
            "> 0 J/(kg K)".into()
        })?;
        check_greater(m, "r_e", self.r_e, "J/(kg K)", 0.0, || {
            "> 0 J/(kg K)".into()
        })?;
        check_greater(m, "r_mix", self.r_mix, "J/(kg K)", 0.0, || {
            "> 0 J/(kg K)".into()
        })?;
        check_greater(m, "t_aft", self.t_aft, "K", 0.0, || "> 0 K".into())?;
        check_greater(m, "e", self.e, "J/kg", 0.0, || "> 0 J/kg".into())?;
        if !(0.0..1.0).contains(&self.k) {
            return Err(AnalysisError::OutOfRange {
                model: m,
                parameter: "k",
                value: self.k,
                unit: "-",
                allowed: "0 <= k < 1 (k = AFR/(AFR+1))".into(),
            });
        }
        Ok(())
    }

    /// Validates, then evaluates Eqs 1–10 and 20 at this operating point.
    ///
    /// `eta_sys` is the closed form Eq. 10; it equals `eta_ke · eta_pe · eta_invest` with
    /// `eta_invest` evaluated at the matched volume ratio (Eq. 9) to round-off. `eta_invest` and
    /// `eta_sys` are not clamped: a negative value means the charge needs more air than the
    /// compressor delivers.
    pub fn analyze(&self) -> Result<FpcAnalysis, AnalysisError> {
        self.validate()?;
        let m = Self::MODEL;
        let volume_ratio =
            matched_volume_ratio(self.pe0, self.ps, self.patm, self.gamma, self.gamma_e);
        let eta_ke_v = eta_ke(
            self.pe0,
            self.patm,
            self.gamma_e,
            self.r_e,
            self.t_aft,
            self.e,
        );
        let eta_pe_v = eta_pe(self.ps, self.patm, self.gamma);
        // Eq. 8 with V_e0 = volume_ratio, V_c0 = 1 (only the ratio enters).
        let eta_invest_v = eta_invest(
            self.pe0,
            volume_ratio,
            self.patm,
            1.0,
            self.r_air,
            self.t_amb,
            self.r_e,
            self.t_aft,
            self.k,
        );
        let eta_sys = eta_sys_closed_form(
            self.pe0,
            self.ps,
            self.patm,
            self.gamma,
            self.gamma_e,
            self.r_e,
            self.t_aft,
            self.r_air,
            self.t_amb,
            self.e,
            self.k,
        );
        let x = x_ratio(self.ps, self.patm, self.gamma);
        Ok(FpcAnalysis {
            eta_ke: check_result(m, "eta_ke", eta_ke_v)?,
            eta_pe: check_result(m, "eta_pe", eta_pe_v)?,
            eta_invest: check_result(m, "eta_invest", eta_invest_v)?,
            eta_sys: check_result(m, "eta_sys", eta_sys)?,
            volume_ratio: check_result(m, "volume_ratio", volume_ratio)?,
            p_inj: check_result(
                m,
                "p_inj",
                injection_pressure(self.pe0, self.r_mix, self.t_amb, self.r_e, self.t_aft),
            )?,
            eta_conversion: check_result(m, "eta_conversion", eta_ke_v * eta_pe_v)?,
            expansion_ratio: check_result(
                m,
                "expansion_ratio",
                full_expansion_volume(self.pe0, 1.0, self.gamma_e, self.patm),
            )?,
            work_per_ve0: check_result(
                m,
                "work_per_ve0",
                expansion_work_full(self.pe0, 1.0, self.gamma_e, self.patm),
            )?,
            compression_work_per_vc0: check_result(
                m,
                "compression_work_per_vc0",
                compression_and_delivery_work(self.patm, 1.0, self.ps, self.gamma),
            )?,
            stored_energy_per_vc0: check_result(
                m,
                "stored_energy_per_vc0",
                stored_energy_of_charge(self.patm, 1.0, self.ps, self.gamma),
            )?,
            delivery_start_ratio: check_result(
                m,
                "delivery_start_ratio",
                delivery_start_volume(1.0, self.ps, self.patm, self.gamma),
            )?,
            charge_density: check_result(
                m,
                "charge_density",
                charge_mass(self.pe0, 1.0, self.r_e, self.t_aft),
            )?,
            c_e: check_result(m, "c_e", c_e(self.pe0, self.patm, self.gamma_e))?,
            x: check_result(m, "x", x)?,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Relative difference, safe for b = 0.
    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs().max(f64::MIN_POSITIVE)
    }

    // Design point of models.md §10.
    const PE0: f64 = 3548e3;
    const PS: f64 = 653e3;
    const PATM: f64 = 101.325e3;
    const GAMMA: f64 = 1.398;
    const GAMMA_E: f64 = 1.249;
    const R_E: f64 = 293.6;
    const R_AIR: f64 = 287.0;
    const R_MIX: f64 = 282.2;
    const T_AFTS: [f64; 5] = [2300.0, 2391.0, 2500.0, 2800.0, 2903.0];

    fn e_mix() -> f64 {
        specific_energy_of_mixture(LHV_PROPANE, AFR_RIOFRIO)
    }

    // ---- identities (round-off tolerances) -------------------------------------------------
    // The closed forms and the direct forms are a handful of powf/mul/sub each, so they agree
    // to ~1e-15; 1e-12 relative leaves room for the one subtraction of nearly equal terms in
    // Eq. 1 / Eq. 4a (a loss of at most two or three digits at these ratios) without hiding a
    // wrong formula (a wrong exponent or factor moves the result by >1e-3).

    #[test]
    fn eq1_direct_equals_closed_form() {
        for (pe0, ve0) in [
            (PE0, 1.258e-6),
            (2.0e6, 6.4e-6),
            (7.0e6, 1.0e-5),
            (0.3e6, 2.0e-6),
        ] {
            let vef = full_expansion_volume(pe0, ve0, GAMMA_E, PATM);
            let direct = expansion_work(pe0, ve0, vef, GAMMA_E, PATM);
            let closed = expansion_work_full(pe0, ve0, GAMMA_E, PATM);
            assert!(rel(direct, closed) < 1e-12, "{direct} vs {closed}");
            // The same number from Eq. 2 times the chemical energy of the charge.
            let m_e0 = charge_mass(pe0, ve0, R_E, 2903.0);
            let via_eta = eta_ke(pe0, PATM, GAMMA_E, R_E, 2903.0, e_mix()) * m_e0 * e_mix();
            assert!(rel(via_eta, closed) < 1e-12);
        }
    }

    #[test]
    fn eq1_is_zero_at_start_and_largest_at_full_expansion() {
        let ve0 = 1.258e-6;
        assert_eq!(expansion_work(PE0, ve0, ve0, GAMMA_E, PATM), 0.0);
        // dW/dV_ef = p(V_ef) − P_atm vanishes where p reaches P_atm, so W_e peaks there.
        let vef = full_expansion_volume(PE0, ve0, GAMMA_E, PATM);
        let w = expansion_work(PE0, ve0, vef, GAMMA_E, PATM);
        assert!(expansion_work(PE0, ve0, vef * 0.999, GAMMA_E, PATM) < w);
        assert!(expansion_work(PE0, ve0, vef * 1.001, GAMMA_E, PATM) < w);
        // And the pressure there is P_atm (isentrope through (P_e0, V_e0)).
        let p_end = PE0 * (ve0 / vef).powf(GAMMA_E);
        assert!(rel(p_end, PATM) < 1e-12);
    }

    #[test]
    fn eq4_sum_equals_closed_form() {
        for (ps, gamma) in [(PS, GAMMA), (PS, 1.4), (235e3, 1.398), (1.0e6, 1.4)] {
            let vc0 = 28.25e-6;
            let vci = delivery_start_volume(vc0, ps, PATM, gamma);
            // The adiabat through (P_atm, V_c0) reaches P_s at V_ci.
            assert!(rel(PATM * (vc0 / vci).powf(gamma), ps) < 1e-12);
            let w1 = compression_work_adiabatic(PATM, vc0, vci, gamma);
            let w2 = delivery_work(ps, PATM, vci, 0.0);
            assert!(w1 < 0.0 && w2 < 0.0, "work done by the gas is negative");
            let closed = compression_and_delivery_work(PATM, vc0, ps, gamma);
            assert!(
                rel((w1 + w2).abs(), closed) < 1e-12,
                "{} vs {closed}",
                w1 + w2
            );
            // Eq. 5 with Eq. 6 equals its combined form, and η_PE = E_stored/|W_c| (Eq. 7).
            let vf = stored_volume(PATM, vc0, ps);
            let e_stored = stored_energy(ps, vf, PATM, gamma);
            assert!(rel(e_stored, stored_energy_of_charge(PATM, vc0, ps, gamma)) < 1e-12);
            assert!(rel(e_stored / closed, eta_pe(ps, PATM, gamma)) < 1e-12);
            assert!(eta_pe(ps, PATM, gamma) < 1.0 / gamma);
        }
    }

    #[test]
    fn eq9_matches_expansion_work_to_compression_work() {
        let vc0 = 28.25e-6;
        let ratio = matched_volume_ratio(PE0, PS, PATM, GAMMA, GAMMA_E);
        let w_e = expansion_work_full(PE0, ratio * vc0, GAMMA_E, PATM);
        let w_c = compression_and_delivery_work(PATM, vc0, PS, GAMMA);
        assert!(rel(w_e, w_c) < 1e-12);
    }

    #[test]
    fn eq10_equals_product_of_eqs_2_7_8_under_eq9() {
        let e = e_mix();
        for t_amb in [295.0, 298.0] {
            for t_aft in T_AFTS {
                let ratio = matched_volume_ratio(PE0, PS, PATM, GAMMA, GAMMA_E);
                let vc0 = 28.25e-6;
                let product = eta_ke(PE0, PATM, GAMMA_E, R_E, t_aft, e)
                    * eta_pe(PS, PATM, GAMMA)
                    * eta_invest(
                        PE0,
                        ratio * vc0,
                        PATM,
                        vc0,
                        R_AIR,
                        t_amb,
                        R_E,
                        t_aft,
                        K_RIOFRIO,
                    );
                let closed = eta_sys_closed_form(
                    PE0, PS, PATM, GAMMA, GAMMA_E, R_E, t_aft, R_AIR, t_amb, e, K_RIOFRIO,
                );
                assert!(
                    rel(closed, product) < 1e-12,
                    "T_AFT {t_aft}: {closed} vs {product}"
                );
            }
        }
    }

    // ---- design point (tolerance: half a unit of the last digit models.md prints) ----------

    #[test]
    fn eq3_specific_energy() {
        // 2787.1 kJ/kg printed to 0.1 kJ/kg → ±0.05 kJ/kg.
        assert!((e_mix() - 2787.1e3).abs() < 50.0, "{}", e_mix());
        assert!(rel(k_from_afr(AFR_RIOFRIO), K_RIOFRIO) < 1e-15);
    }

    #[test]
    fn design_point_expansion_and_volume_ratio() {
        let d = FpcDesign::default().analyze().unwrap();
        // models.md prints 17.24; the computed value is 17.2347 (which would round to 17.23;
        // P_atm = 101.3 kPa would give 17.2386). Tolerance 0.01 = one printed digit, to cover
        // that rounding; a wrong exponent (γ_e in place of 1/γ_e) would be off by a factor > 5.
        assert!(
            (d.expansion_ratio - 17.24).abs() < 0.01,
            "{}",
            d.expansion_ratio
        );
        // 0.04454 printed to 1e-5 → ±5e-6. It needs γ = 1.398: γ = 1.4 gives 0.04459.
        assert!(
            (d.volume_ratio - 0.04454).abs() < 5e-6,
            "{}",
            d.volume_ratio
        );
        let r14 = matched_volume_ratio(PE0, PS, PATM, 1.4, GAMMA_E);
        assert!((r14 - 0.04459).abs() < 5e-6, "{r14}");
    }

    #[test]
    fn design_point_eta_pe_needs_gamma_1398() {
        // 0.4208 printed to 1e-4 → ±5e-5. γ = 1.398 gives 0.42084; γ = 1.4 gives 0.41944,
        // which would print as 0.4194, so models.md's 0.4208 is γ = 1.398.
        assert!((eta_pe(PS, PATM, 1.398) - 0.4208).abs() < 5e-5);
        assert!((eta_pe(PS, PATM, 1.4) - 0.4194).abs() < 5e-5);
    }

    #[test]
    fn design_point_eta_sys_range() {
        // models.md: η_sys = 13.1–17.3 %, η_KE = 0.38–0.48, η_invest = 0.82–0.85 for
        // T_AFT 2300–2903 K. Printed to 0.1 % / 0.01 → ±0.05 % / ±0.005. Both T_amb = 295 K
        // and 298 K round to the same printed values.
        for t_amb in [295.0, 298.0] {
            let lo = FpcDesign {
                t_aft: 2300.0,
                t_amb,
                ..FpcDesign::default()
            }
            .analyze()
            .unwrap();
            let hi = FpcDesign {
                t_aft: 2903.0,
                t_amb,
                ..FpcDesign::default()
            }
            .analyze()
            .unwrap();
            assert!((lo.eta_sys - 0.131).abs() < 5e-4, "{}", lo.eta_sys);
            assert!((hi.eta_sys - 0.173).abs() < 5e-4, "{}", hi.eta_sys);
            assert!((lo.eta_ke - 0.38).abs() < 5e-3 && (hi.eta_ke - 0.48).abs() < 5e-3);
            // η_invest's low end is T_amb-sensitive: 0.8162 at 295 K ("0.82" as printed) but
            // 0.8143 at 298 K ("0.81"); so models.md's 0.82–0.85 used T_amb = 295 K.
            let invest_lo = if t_amb == 295.0 { 0.82 } else { 0.81 };
            assert!(
                (lo.eta_invest - invest_lo).abs() < 5e-3,
                "{}",
                lo.eta_invest
            );
            assert!((hi.eta_invest - 0.85).abs() < 5e-3, "{}", hi.eta_invest);
            for a in [&lo, &hi] {
                assert!(rel(a.eta_sys, a.eta_ke * a.eta_pe * a.eta_invest) < 1e-12);
                assert!(rel(a.eta_conversion, a.eta_ke * a.eta_pe) < 1e-15);
            }
        }
        // η_sys grows with P_e0 ("up to 20 %", Fig. 3): 19–21 % at 5–7 MPa (models.md §10).
        let at = |pe0: f64| {
            FpcDesign {
                pe0,
                ..FpcDesign::default()
            }
            .analyze()
            .unwrap()
            .eta_sys
        };
        assert!(at(5e6) > at(PE0) && at(7e6) > at(5e6));
        assert!((0.185..0.215).contains(&at(5e6)) && (0.185..0.215).contains(&at(7e6)));
    }

    #[test]
    fn design_point_injection_pressure() {
        // ≈ 350 kPa (models.md §10); computed 350.07 kPa; ±0.5 kPa = half of the printed 1 kPa.
        let d = FpcDesign::default();
        assert_eq!(d.t_amb, 298.0);
        let a = d.analyze().unwrap();
        assert!((a.p_inj - 350e3).abs() < 500.0, "{}", a.p_inj);
        let direct = injection_pressure(PE0, R_MIX, 298.0, R_E, 2903.0);
        assert_eq!(a.p_inj, direct);
    }

    // ---- the experimental shot of [R] §5.3 ---------------------------------------------------

    const V_RES: f64 = 1.866e-4;
    const P1: f64 = 222.75e3;
    const P2: f64 = 235e3;

    #[test]
    fn shot_eq5_reservoir_energy() {
        // [R] quotes 0.00248337 kJ; γ = 1.4 with P_atm = 101.0 kPa reproduces it (computed
        // 2.4833714 J, 6e-7 relative), so 1e-5 relative (below the 6 printed digits) is tight
        // enough to tell it from γ = 1.398 / 101.325 kPa, which gives 2.4855 J (printed to
        // 1e-4 J → ±5e-5 J).
        let de = reservoir_energy_change(V_RES, P1, P2, 101.0e3, 1.4);
        assert!(rel(de, 2.48337) < 1e-5, "{de}");
        let de2 = reservoir_energy_change(V_RES, P1, P2, 101.325e3, 1.398);
        assert!((de2 - 2.4855).abs() < 5e-5, "{de2}");
        // models.md §9: Eq. 5 of the *added mass* alone is a different (smaller) number,
        // 1.22 J: the existing contents are recompressed. Δm = ΔP V/(R T) at 295 K = 2.70e-5 kg.
        let dm = (P2 - P1) * V_RES / (R_AIR * 295.0);
        assert!((dm - 2.70e-5).abs() < 5e-8);
        let v_added = dm * R_AIR * 295.0 / P2;
        let e_added = stored_energy(P2, v_added, 101.325e3, 1.398);
        assert!((e_added - 1.22).abs() < 5e-3, "{e_added}");
    }

    #[test]
    fn shot_eq24_eq25_and_eta_sys() {
        let de = reservoir_energy_change(V_RES, P1, P2, 101.0e3, 1.4);
        let eta_t = eta_total(de, 1.05e-6, LHV_PROPANE);
        // 5.103 % printed to 0.001 % → ±5e-6 (computed 5.1027 %).
        assert!((eta_t - 0.05103).abs() < 5e-6, "{eta_t}");
        // Eq. 25 as printed: (2.69 − 1.645)/2.69, where 1.645e-5 kg = k m_e0.
        let m_e0 = 1.645e-5 / K_RIOFRIO;
        assert!((m_e0 - 1.750e-5).abs() < 5e-9, "m_e0 = {m_e0}");
        // Fuel in the charge: m_e0/(AFR+1) = 1.0525e-6 kg, consistent with 1.05e-6 kg.
        assert!((m_e0 / (AFR_RIOFRIO + 1.0) - 1.0525e-6).abs() < 5e-11);
        let eta_i = eta_invest_from_masses(2.69e-5, m_e0, K_RIOFRIO);
        // 38.85 % printed to 0.01 % → ±5e-5 (computed 38.848 %).
        assert!((eta_i - 0.3885).abs() < 5e-5, "{eta_i}");
        // η_sys = 5.103 % × 38.85 % = 1.98 % (±0.005 %); [R]'s 1.99 % is 5.10 × 0.39.
        assert!((eta_t * eta_i - 0.0198).abs() < 5e-5, "{}", eta_t * eta_i);
        assert!((0.0510_f64 * 0.39 - 0.0199).abs() < 5e-5);
    }

    #[test]
    fn shot_eq23_injection() {
        // models.md §10: m_e0 = 1.750e-5 kg in 6.4 mL at 295 K → P_inj ≈ 306 kPa abs,
        // T_inj ≈ 397 K (both printed to 1 unit → ±0.5 unit), γ_mix = 1.366.
        let m_e0 = 1.645e-5 / K_RIOFRIO;
        let (ve0, t_room, g_mix) = (6.4e-6, 295.0, 1.366);
        let p_inj = injection_pressure_for_mass(PATM, ve0, R_MIX, t_room, m_e0, g_mix);
        assert!((p_inj - 306e3).abs() < 500.0, "{p_inj}");
        let t_inj = injection_temperature(t_room, p_inj, PATM, g_mix);
        assert!((t_inj - 397.0).abs() < 0.5, "{t_inj}");
        // Round trip through Eq. 23 (round-off only).
        assert!(rel(injected_mass(PATM, ve0, R_MIX, t_room, p_inj, g_mix), m_e0) < 1e-12);
        // Eq. 22 right-hand side holds at (P_inj, T_inj).
        assert!(rel(p_inj * ve0 / (R_MIX * t_inj), m_e0) < 1e-12);
        // P_e0 = m_e0 R_e T_AFT/V_e0 ≈ 1.9–2.4 MPa for T_AFT 2300–2903 K (±0.05 MPa).
        let pe0_lo = m_e0 * R_E * 2300.0 / ve0;
        let pe0_hi = m_e0 * R_E * 2903.0 / ve0;
        assert!((pe0_lo - 1.85e6).abs() < 0.05e6 && (pe0_hi - 2.35e6).abs() < 0.05e6);
    }

    #[test]
    fn shot_theory_5_19_percent_is_not_eq10() {
        // [R]'s "theoretical 5.19 %" cannot come from Eq. 10: at the shot's conditions (P_e0
        // from the injected mass, P_s = 222.75–235 kPa) Eq. 10 gives 15.6–22.6 % (models.md
        // says 17–23 %; the low end depends on P_e0/T_AFT pairing). Margin: > 3× 5.19 %.
        let m_e0 = 1.645e-5 / K_RIOFRIO;
        for ps in [P1, P2] {
            for t_aft in [2300.0, 2903.0] {
                let pe0 = m_e0 * R_E * t_aft / 6.4e-6;
                let eta = eta_sys_closed_form(
                    pe0,
                    ps,
                    PATM,
                    GAMMA,
                    GAMMA_E,
                    R_E,
                    t_aft,
                    R_AIR,
                    295.0,
                    e_mix(),
                    K_RIOFRIO,
                );
                assert!((0.15..0.23).contains(&eta), "{eta}");
            }
        }
    }

    #[test]
    fn table1_arithmetic() {
        // Printed to 1 kJ/kg → ±0.5 kJ/kg (theory computes 723.06, so the paper's 725 is a typo).
        assert!((delivered_work_density(180e3, 1.0, 0.5) - 90e3).abs() < 500.0);
        let theory = delivered_work_density(46_350e3, 0.052, 0.3);
        assert!((theory - 723e3).abs() < 500.0, "{theory}");
        assert!((theory - 725e3).abs() > 1e3);
        let exper = delivered_work_density(46_350e3, 0.0199, 0.3);
        assert!((exper - 277e3).abs() < 500.0, "{exper}");
        // Ratios to batteries 8.0 and 3.1 (±0.05).
        assert!((theory / 90e3 - 8.0).abs() < 0.05 && (exper / 90e3 - 3.1).abs() < 0.05);
    }

    // ---- validation and serialisation ---------------------------------------------------------

    #[test]
    fn default_design_validates() {
        FpcDesign::default().validate().unwrap();
    }

    #[test]
    fn validation_errors_name_the_field() {
        type Setter = fn(&mut FpcDesign, f64);
        let setters: [(&str, Setter, f64); 12] = [
            ("pe0", |d, v| d.pe0 = v, 50e3),
            ("ps", |d, v| d.ps = v, 100e3),
            ("patm", |d, v| d.patm = v, 0.0),
            ("t_amb", |d, v| d.t_amb = v, -1.0),
            ("gamma", |d, v| d.gamma = v, 1.0),
            ("gamma_e", |d, v| d.gamma_e = v, 0.9),
            ("r_air", |d, v| d.r_air = v, 0.0),
            ("r_e", |d, v| d.r_e = v, -293.6),
            ("r_mix", |d, v| d.r_mix = v, 0.0),
            ("t_aft", |d, v| d.t_aft = v, 0.0),
            ("e", |d, v| d.e = v, 0.0),
            ("k", |d, v| d.k = v, 1.0),
        ];
        for (name, set, bad) in setters {
            // Non-finite values.
            for v in [f64::NAN, f64::INFINITY] {
                let mut d = FpcDesign::default();
                set(&mut d, v);
                match d.validate() {
                    Err(AnalysisError::NotFinite {
                        model, parameter, ..
                    }) => {
                        assert_eq!((model, parameter), ("FpcDesign", name));
                    }
                    other => panic!("{name} = {v}: {other:?}"),
                }
                assert!(d.analyze().is_err());
            }
            // Finite but out of range.
            let mut d = FpcDesign::default();
            set(&mut d, bad);
            let err = d.validate().unwrap_err();
            match &err {
                AnalysisError::OutOfRange {
                    parameter, value, ..
                } => {
                    assert_eq!(*parameter, name);
                    assert_eq!(*value, bad);
                }
                other => panic!("{name} = {bad}: {other:?}"),
            }
            let msg = err.to_string();
            assert!(msg.contains(&format!("`{name}`")), "{msg}");
            assert!(msg.contains("allowed"), "{msg}");
        }
        // pe0 must exceed patm, and the message says so with the number.
        let d = FpcDesign {
            pe0: 101e3,
            ..FpcDesign::default()
        };
        let msg = d.validate().unwrap_err().to_string();
        assert!(
            msg.contains("pe0") && msg.contains("> patm = 101325 Pa"),
            "{msg}"
        );
    }

    #[test]
    fn analysis_json_keys() {
        let a = FpcDesign::default().analyze().unwrap();
        let v = serde_json::to_value(&a).unwrap();
        let obj = v.as_object().unwrap();
        for key in [
            "eta_ke",
            "eta_pe",
            "eta_invest",
            "eta_sys",
            "volume_ratio",
            "p_inj",
        ] {
            assert!(
                obj.get(key).and_then(|x| x.as_f64()).is_some(),
                "missing {key}"
            );
        }
        assert_eq!(obj["p_inj"].as_f64().unwrap(), a.p_inj);
        let back: FpcAnalysis = serde_json::from_value(v).unwrap();
        assert_eq!(back, a);
    }

    #[test]
    fn design_deserialises_with_default_k_and_rejects_unknown_fields() {
        let mut v = serde_json::to_value(FpcDesign::default()).unwrap();
        v.as_object_mut().unwrap().remove("k");
        let d: FpcDesign = serde_json::from_value(v.clone()).unwrap();
        assert_eq!(d.k, K_RIOFRIO);
        v.as_object_mut()
            .unwrap()
            .insert("p_e0".into(), serde_json::json!(1.0));
        assert!(serde_json::from_value::<FpcDesign>(v).is_err());
    }
}
