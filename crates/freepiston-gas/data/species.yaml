# Built-in species of freepiston-gas (Cantera YAML, `species:` list only).
#
# Sources:
#   N2, O2, AR, CO2, H2O, C3H8, CO, H2, OH, CH4
#       copied verbatim (thermo, composition, note, transport) from gri30.yaml,
#       GRI-Mech 3.0 (Smith, Golden, Frenklach et al., 1999,
#       http://combustion.berkeley.edu/gri-mech/version30/text30.html).
#   NC12H26 (n-dodecane)
#       species `c12h26` of nDodecane_Reitz.yaml (Wang, Ra, Jia, Reitz,
#       Fuel 136 (2014) 25-36, doi:10.1016/j.fuel.2014.07.028; LLNL-derived
#       thermo), renamed to NC12H26; its Redlich-Kwong equation-of-state block
#       is dropped because freepiston-gas treats every species as an ideal gas.
#   NC7H16 (n-heptane)
#       not present in nDodecane_Reitz.yaml (it has only C7 radicals and
#       oxygenates). Coefficients are the LLNL n-heptane thermo (7/19/00), as
#       tabulated in docs/models.md §12 (read from
#       AMReX-Combustion/PelePhysics Mechanisms/heptane_lu_88sk/therm_upper.dat),
#       and cross-checked digit by digit against two further public copies of the
#       same LLNL record. No transport data.
#
# The gri30.yaml and nDodecane_Reitz.yaml files are data as distributed with
# Cantera 3.2, BSD-3 licence ("for illustration purposes only").
#
# NASA-7 coefficients are dimensionless (cp/R, h/RT, s/R), so no `units:` block
# is needed. Canonical names: N2 O2 AR CO2 H2O C3H8 CO H2 OH CH4 NC7H16 NC12H26.

description: |-
  freepiston-gas built-in species: GRI-Mech 3.0 (N2, O2, AR, CO2, H2O, C3H8,
  CO, H2, OH, CH4), LLNL n-heptane (NC7H16) and Reitz/LLNL n-dodecane
  (NC12H26). Data as distributed with Cantera 3.2, BSD-3 licence.

species:
- name: N2
  composition: {N: 2}
  thermo:
    model: NASA7
    temperature-ranges: [300.0, 1000.0, 5000.0]
    data:
    - [3.298677, 1.4082404e-03, -3.963222e-06, 5.641515e-09, -2.444854e-12,
      -1020.8999, 3.950372]
    - [2.92664, 1.4879768e-03, -5.68476e-07, 1.0097038e-10, -6.753351e-15,
      -922.7977, 5.980528]
    note: '121286'
  transport:
    model: gas
    geometry: linear
    well-depth: 97.53
    diameter: 3.621
    polarizability: 1.76
    rotational-relaxation: 4.0
- name: O2
  composition: {O: 2}
  thermo:
    model: NASA7
    temperature-ranges: [200.0, 1000.0, 3500.0]
    data:
    - [3.78245636, -2.99673416e-03, 9.84730201e-06, -9.68129509e-09, 3.24372837e-12,
      -1063.94356, 3.65767573]
    - [3.28253784, 1.48308754e-03, -7.57966669e-07, 2.09470555e-10, -2.16717794e-14,
      -1088.45772, 5.45323129]
    note: TPIS89
  transport:
    model: gas
    geometry: linear
    well-depth: 107.4
    diameter: 3.458
    polarizability: 1.6
    rotational-relaxation: 3.8
- name: AR
  composition: {Ar: 1}
  thermo:
    model: NASA7
    temperature-ranges: [300.0, 1000.0, 5000.0]
    data:
    - [2.5, 0.0, 0.0, 0.0, 0.0, -745.375, 4.366]
    - [2.5, 0.0, 0.0, 0.0, 0.0, -745.375, 4.366]
    note: '120186'
  transport:
    model: gas
    geometry: atom
    well-depth: 136.5
    diameter: 3.33
- name: CO2
  composition: {C: 1, O: 2}
  thermo:
    model: NASA7
    temperature-ranges: [200.0, 1000.0, 3500.0]
    data:
    - [2.35677352, 8.98459677e-03, -7.12356269e-06, 2.45919022e-09, -1.43699548e-13,
      -4.83719697e+04, 9.90105222]
    - [3.85746029, 4.41437026e-03, -2.21481404e-06, 5.23490188e-10, -4.72084164e-14,
      -4.8759166e+04, 2.27163806]
    note: L7/88
  transport:
    model: gas
    geometry: linear
    well-depth: 244.0
    diameter: 3.763
    polarizability: 2.65
    rotational-relaxation: 2.1
- name: H2O
  composition: {H: 2, O: 1}
  thermo:
    model: NASA7
    temperature-ranges: [200.0, 1000.0, 3500.0]
    data:
    - [4.19864056, -2.0364341e-03, 6.52040211e-06, -5.48797062e-09, 1.77197817e-12,
      -3.02937267e+04, -0.849032208]
    - [3.03399249, 2.17691804e-03, -1.64072518e-07, -9.7041987e-11, 1.68200992e-14,
      -3.00042971e+04, 4.9667701]
    note: L8/89
  transport:
    model: gas
    geometry: nonlinear
    well-depth: 572.4
    diameter: 2.605
    dipole: 1.844
    rotational-relaxation: 4.0
- name: C3H8
  composition: {C: 3, H: 8}
  thermo:
    model: NASA7
    temperature-ranges: [300.0, 1000.0, 5000.0]
    data:
    - [0.93355381, 0.026424579, 6.1059727e-06, -2.1977499e-08, 9.5149253e-12,
      -1.395852e+04, 19.201691]
    - [7.5341368, 0.018872239, -6.2718491e-06, 9.1475649e-10, -4.7838069e-14,
      -1.6467516e+04, -17.892349]
    note: L4/85
  transport:
    model: gas
    geometry: nonlinear
    well-depth: 266.8
    diameter: 4.982
    rotational-relaxation: 1.0
- name: CO
  composition: {C: 1, O: 1}
  thermo:
    model: NASA7
    temperature-ranges: [200.0, 1000.0, 3500.0]
    data:
    - [3.57953347, -6.1035368e-04, 1.01681433e-06, 9.07005884e-10, -9.04424499e-13,
      -1.4344086e+04, 3.50840928]
    - [2.71518561, 2.06252743e-03, -9.98825771e-07, 2.30053008e-10, -2.03647716e-14,
      -1.41518724e+04, 7.81868772]
    note: TPIS79
  transport:
    model: gas
    geometry: linear
    well-depth: 98.1
    diameter: 3.65
    polarizability: 1.95
    rotational-relaxation: 1.8
- name: H2
  composition: {H: 2}
  thermo:
    model: NASA7
    temperature-ranges: [200.0, 1000.0, 3500.0]
    data:
    - [2.34433112, 7.98052075e-03, -1.9478151e-05, 2.01572094e-08, -7.37611761e-12,
      -917.935173, 0.683010238]
    - [3.3372792, -4.94024731e-05, 4.99456778e-07, -1.79566394e-10, 2.00255376e-14,
      -950.158922, -3.20502331]
    note: TPIS78
  transport:
    model: gas
    geometry: linear
    well-depth: 38.0
    diameter: 2.92
    polarizability: 0.79
    rotational-relaxation: 280.0
- name: OH
  composition: {O: 1, H: 1}
  thermo:
    model: NASA7
    temperature-ranges: [200.0, 1000.0, 3500.0]
    data:
    - [3.99201543, -2.40131752e-03, 4.61793841e-06, -3.88113333e-09, 1.3641147e-12,
      3615.08056, -0.103925458]
    - [3.09288767, 5.48429716e-04, 1.26505228e-07, -8.79461556e-11, 1.17412376e-14,
      3858.657, 4.4766961]
    note: RUS78
  transport:
    model: gas
    geometry: linear
    well-depth: 80.0
    diameter: 2.75
- name: CH4
  composition: {C: 1, H: 4}
  thermo:
    model: NASA7
    temperature-ranges: [200.0, 1000.0, 3500.0]
    data:
    - [5.14987613, -0.0136709788, 4.91800599e-05, -4.84743026e-08, 1.66693956e-11,
      -1.02466476e+04, -4.64130376]
    - [0.074851495, 0.0133909467, -5.73285809e-06, 1.22292535e-09, -1.0181523e-13,
      -9468.34459, 18.437318]
    note: L8/88
  transport:
    model: gas
    geometry: nonlinear
    well-depth: 141.4
    diameter: 3.746
    polarizability: 2.6
    rotational-relaxation: 13.0
- name: NC7H16
  composition: {C: 7, H: 16}
  thermo:
    model: NASA7
    temperature-ranges: [300.0, 1391.0, 5000.0]
    data:
    - [-1.26836187, 0.085435582, -5.25346786e-05, 1.62945721e-08, -2.02394925e-12,
      -2.56586565e+04, 35.3732912]
    - [22.2148969, 0.034767575, -1.18407129e-05, 1.83298478e-09, -1.06130266e-13,
      -3.42760081e+04, -92.3040196]
    note: LLNL n-heptane 7/19/00 (see header)
- name: NC12H26
  composition: {C: 12, H: 26}
  thermo:
    model: NASA7
    temperature-ranges: [300.0, 1391.0, 5000.0]
    data:
    - [-2.62181594, 0.147237711, -9.43970271e-05, 3.07441268e-08, -4.0360223e-12,
      -4.00654253e+04, 50.0994626]
    - [38.5095037, 0.0563550048, -1.914932e-05, 2.96024862e-09, -1.7124415e-13,
      -5.48843465e+04, -172.670922]
  note: -therm (nDodecane_Reitz.yaml species c12h26)
