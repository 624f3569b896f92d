"""NIST StRD nonlinear regression problems with certified values, for benchmarks/bench_global.py.

Source: NIST/ITL Statistical Reference Datasets, nonlinear regression,
https://www.itl.nist.gov/div898/strd/nls/nls_main.shtml (files
https://www.itl.nist.gov/div898/strd/nls/data/LINKS/DATA/<name>.dat). The numbers below are
copied verbatim (decimal text) from the copies of those files in the lmfit-py repository,
github.com/lmfit/lmfit-py, paths NIST_STRD/MGH09.dat, NIST_STRD/BoxBOD.dat,
NIST_STRD/Misra1a.dat, NIST_STRD/Thurber.dat, NIST_STRD/Kirby2.dat, NIST_STRD/MGH17.dat,
NIST_STRD/Lanczos3.dat and NIST_STRD/Lanczos2.dat (commit
ed4d75bead281cbfe98282555c9e13ed0ab72540 last touched them; read at fe389bbbd1fe).

Each problem: the model (written with boundfit's ``@model``, in NIST's form), the data as
decimal text, NIST's two start vectors, the certified parameters and the certified residual
sum of squares (11 significant digits: the exact value lies within half a unit of the last
digit of it, :func:`certified_rss_interval`), and the search box used by the benchmark.

``Problem.data(exact=False)``: the doubles nearest to NIST's decimals (what a user would
load); ``exact=True`` passes the decimals as ``Decimal`` so that boundfit encloses them
(y and x that are not doubles become point enclosures / interval inputs): the certified
values are those of the decimal data.

The boxes (parameters b1..bn, NIST's names):

* MGH09: [0, 1]^4 (issue 14's box). Start 2 (0.25, 0.39, 0.415, 0.39) and the certified
  point lie in it; start 1 (25, 39, 41.5, 39) does not. With b3, b4 >= 0 and x > 0 the
  denominator x^2 + b3 x + b4 is positive. The local minimum at infinity NIST mentions
  (S = 0.00102734...) is outside any finite box.
* BoxBOD: b1 in [0, 1000], b2 in [0, 10]: both starts (1, 1) and (100, 0.75) inside.
* Misra1a: b1 in [0, 1000], b2 in [0, 0.01]: both starts (500, 1e-4), (250, 5e-4) inside.
* Thurber: b1 [0, 2000], b2 [0, 3000], b3 [0, 1000], b4 [0, 150], b5 [0, 2], b6 [0, 1],
  b7 [0, 0.1]: both starts inside; the denominator 1 + b5 x + b6 x^2 + b7 x^3 vanishes inside
  this box for x < 0 (poles), a real global search.
* Kirby2: b1 [0, 4], b2 [-0.3, 0], b3 [0, 0.006], b4 [-0.003, 0], b5 [0, 4e-5]: both starts
  inside; the denominator 1 + b4 x + b5 x^2 >= 1 - 0.003 * 78.4 > 0 over the data.
* MGH17 (5 parameters, 33 data): b1 [0, 1], b2 [0, 3], b3 [-3, 0], b4 [0, 0.05],
  b5 [0, 0.05]: start 2 (0.5, 1.5, -1, 0.01, 0.02) and the certified point (0.375, 1.94,
  -1.46, 0.0129, 0.0221) inside (the hull of both, widened to whole ranges of each sign),
  start 1 (50, 150, -100, 1, 2) not. The two exponential terms can be swapped
  ((b2, b4) <-> (b3, b5)); the signs of b2 >= 0 >= b3 order them, so the box holds one
  copy of the minimiser; b4 = b5 (one term) lies inside, a real valley.
* Lanczos3 and Lanczos2 (6 parameters, 24 data; the same model and starts): amplitudes
  b1, b3, b5 in [0, 5], rates b2 [0, 2], b4 [2, 4.5], b6 [4.5, 8]. The three terms can be
  permuted (6 copies of every minimiser); the rates' ranges are disjoint, b2 < b4 < b6,
  so that the box holds one copy. Start 2 (0.5, 0.7, 3.6, 4.2, 4, 6.3) and the certified
  points (rates near 1, 3, 5) inside; start 1 (b4 = 5.5) not.
"""

from __future__ import annotations

from dataclasses import dataclass
from decimal import Decimal

import numpy as np

from boundfit import Data, exp, model

__all__ = ["Problem", "PROBLEMS", "problem", "certified_rss_interval"]


@model(inputs=["x"], params=["b1", "b2", "b3", "b4"])
def mgh09(x, b1, b2, b3, b4):
    """MGH09 (Kowalik and Osborne): y = b1*(x**2 + x*b2) / (x**2 + x*b3 + b4)."""
    return b1 * (x**2 + x * b2) / (x**2 + x * b3 + b4)


@model(inputs=["x"], params=["b1", "b2"])
def exp_rise(x, b1, b2):
    """BoxBOD and Misra1a: y = b1*(1 - exp(-b2*x))."""
    return b1 * (1 - exp(-b2 * x))


@model(inputs=["x"], params=["b1", "b2", "b3", "b4", "b5", "b6", "b7"])
def thurber(x, b1, b2, b3, b4, b5, b6, b7):
    """Thurber: y = (b1 + b2*x + b3*x**2 + b4*x**3) / (1 + b5*x + b6*x**2 + b7*x**3)."""
    return (b1 + b2 * x + b3 * x**2 + b4 * x**3) / (1 + b5 * x + b6 * x**2 + b7 * x**3)


@model(inputs=["x"], params=["b1", "b2", "b3", "b4", "b5"])
def kirby2(x, b1, b2, b3, b4, b5):
    """Kirby2: y = (b1 + b2*x + b3*x**2) / (1 + b4*x + b5*x**2)."""
    return (b1 + b2 * x + b3 * x**2) / (1 + b4 * x + b5 * x**2)


@model(inputs=["x"], params=["b1", "b2", "b3", "b4", "b5"])
def mgh17(x, b1, b2, b3, b4, b5):
    """MGH17 (Osborne 1): y = b1 + b2*exp(-x*b4) + b3*exp(-x*b5)."""
    return b1 + b2 * exp(-x * b4) + b3 * exp(-x * b5)


@model(inputs=["x"], params=["b1", "b2", "b3", "b4", "b5", "b6"])
def lanczos(x, b1, b2, b3, b4, b5, b6):
    """Lanczos1/2/3: y = b1*exp(-b2*x) + b3*exp(-b4*x) + b5*exp(-b6*x)."""
    return b1 * exp(-b2 * x) + b3 * exp(-b4 * x) + b5 * exp(-b6 * x)


_MGH09_DATA = """\
  1.957000E-01 4.000000E+00
  1.947000E-01 2.000000E+00
  1.735000E-01 1.000000E+00
  1.600000E-01 5.000000E-01
  8.440000E-02 2.500000E-01
  6.270000E-02 1.670000E-01
  4.560000E-02 1.250000E-01
  3.420000E-02 1.000000E-01
  3.230000E-02 8.330000E-02
  2.350000E-02 7.140000E-02
  2.460000E-02 6.250000E-02
"""
_MGH09_CERTIFIED = {"b1": "1.9280693458E-01", "b2": "1.9128232873E-01", "b3": "1.2305650693E-01", "b4": "1.3606233068E-01"}
_MGH09_START1 = {"b1": 25, "b2": 39, "b3": 41.5, "b4": 39}
_MGH09_START2 = {"b1": 0.25, "b2": 0.39, "b3": 0.415, "b4": 0.39}
_MGH09_RSS = "3.0750560385E-04"

_BOXBOD_DATA = """\
           109            1
           149            2
           149            3
           191            5
           213            7
           224           10
"""
_BOXBOD_CERTIFIED = {"b1": "2.1380940889E+02", "b2": "5.4723748542E-01"}
_BOXBOD_START1 = {"b1": 1, "b2": 1}
_BOXBOD_START2 = {"b1": 100, "b2": 0.75}
_BOXBOD_RSS = "1.1680088766E+03"

_MISRA1A_DATA = """\
       10.07E0       77.6E0
       14.73E0      114.9E0
       17.94E0      141.1E0
       23.93E0      190.8E0
       29.61E0      239.9E0
       35.18E0      289.0E0
       40.02E0      332.8E0
       44.82E0      378.4E0
       50.76E0      434.8E0
       55.05E0      477.3E0
       61.01E0      536.8E0
       66.40E0      593.1E0
       75.47E0      689.1E0
       81.78E0      760.0E0
"""
_MISRA1A_CERTIFIED = {"b1": "2.3894212918E+02", "b2": "5.5015643181E-04"}
_MISRA1A_START1 = {"b1": 500, "b2": 0.0001}
_MISRA1A_START2 = {"b1": 250, "b2": 0.0005}
_MISRA1A_RSS = "1.2455138894E-01"

_THURBER_DATA = """\
      80.574E0     -3.067E0
      84.248E0     -2.981E0
      87.264E0     -2.921E0
      87.195E0     -2.912E0
      89.076E0     -2.840E0
      89.608E0     -2.797E0
      89.868E0     -2.702E0
      90.101E0     -2.699E0
      92.405E0     -2.633E0
      95.854E0     -2.481E0
     100.696E0     -2.363E0
     101.060E0     -2.322E0
     401.672E0     -1.501E0
     390.724E0     -1.460E0
     567.534E0     -1.274E0
     635.316E0     -1.212E0
     733.054E0     -1.100E0
     759.087E0     -1.046E0
     894.206E0     -0.915E0
     990.785E0     -0.714E0
    1090.109E0     -0.566E0
    1080.914E0     -0.545E0
    1122.643E0     -0.400E0
    1178.351E0     -0.309E0
    1260.531E0     -0.109E0
    1273.514E0     -0.103E0
    1288.339E0      0.010E0
    1327.543E0      0.119E0
    1353.863E0      0.377E0
    1414.509E0      0.790E0
    1425.208E0      0.963E0
    1421.384E0      1.006E0
    1442.962E0      1.115E0
    1464.350E0      1.572E0
    1468.705E0      1.841E0
    1447.894E0      2.047E0
    1457.628E0      2.200E0
"""
_THURBER_CERTIFIED = {"b1": "1.2881396800E+03", "b2": "1.4910792535E+03", "b3": "5.8323836877E+02", "b4": "7.5416644291E+01", "b5": "9.6629502864E-01", "b6": "3.9797285797E-01", "b7": "4.9727297349E-02"}
_THURBER_START1 = {"b1": 1000, "b2": 1000, "b3": 400, "b4": 40, "b5": 0.7, "b6": 0.3, "b7": 0.03}
_THURBER_START2 = {"b1": 1300, "b2": 1500, "b3": 500, "b4": 75, "b5": 1, "b6": 0.4, "b7": 0.05}
_THURBER_RSS = "5.6427082397E+03"

_KIRBY2_DATA = """\
      0.0082E0       9.65E0
      0.0112E0      10.74E0
      0.0149E0      11.81E0
      0.0198E0      12.88E0
      0.0248E0      14.06E0
      0.0324E0      15.28E0
      0.0420E0      16.63E0
      0.0549E0      18.19E0
      0.0719E0      19.88E0
      0.0963E0      21.84E0
      0.1291E0      24.00E0
      0.1710E0      26.25E0
      0.2314E0      28.86E0
      0.3227E0      31.85E0
      0.4809E0      35.79E0
      0.7084E0      40.18E0
      1.0220E0      44.74E0
      1.4580E0      49.53E0
      1.9520E0      53.94E0
      2.5410E0      58.29E0
      3.2230E0      62.63E0
      3.9990E0      67.03E0
      4.8520E0      71.25E0
      5.7320E0      75.22E0
      6.7270E0      79.33E0
      7.8350E0      83.56E0
      9.0250E0      87.75E0
     10.2670E0      91.93E0
     11.5780E0      96.10E0
     12.9440E0     100.28E0
     14.3770E0     104.46E0
     15.8560E0     108.66E0
     17.3310E0     112.71E0
     18.8850E0     116.88E0
     20.5750E0     121.33E0
     22.3200E0     125.79E0
     22.3030E0     125.79E0
     23.4600E0     128.74E0
     24.0600E0     130.27E0
     25.2720E0     133.33E0
     25.8530E0     134.79E0
     27.1100E0     137.93E0
     27.6580E0     139.33E0
     28.9240E0     142.46E0
     29.5110E0     143.90E0
     30.7100E0     146.91E0
     31.3500E0     148.51E0
     32.5200E0     151.41E0
     33.2300E0     153.17E0
     34.3300E0     155.97E0
     35.0600E0     157.76E0
     36.1700E0     160.56E0
     36.8400E0     162.30E0
     38.0100E0     165.21E0
     38.6700E0     166.90E0
     39.8700E0     169.92E0
     40.0300E0     170.32E0
     40.5000E0     171.54E0
     41.3700E0     173.79E0
     41.6700E0     174.57E0
     42.3100E0     176.25E0
     42.7300E0     177.34E0
     43.4600E0     179.19E0
     44.1400E0     181.02E0
     44.5500E0     182.08E0
     45.2200E0     183.88E0
     45.9200E0     185.75E0
     46.3000E0     186.80E0
     47.0000E0     188.63E0
     47.6800E0     190.45E0
     48.0600E0     191.48E0
     48.7400E0     193.35E0
     49.4100E0     195.22E0
     49.7600E0     196.23E0
     50.4300E0     198.05E0
     51.1100E0     199.97E0
     51.5000E0     201.06E0
     52.1200E0     202.83E0
     52.7600E0     204.69E0
     53.1800E0     205.86E0
     53.7800E0     207.58E0
     54.4600E0     209.50E0
     54.8300E0     210.65E0
     55.4000E0     212.33E0
     56.4300E0     215.43E0
     57.0300E0     217.16E0
     58.0000E0     220.21E0
     58.6100E0     221.98E0
     59.5800E0     225.06E0
     60.1100E0     226.79E0
     61.1000E0     229.92E0
     61.6500E0     231.69E0
     62.5900E0     234.77E0
     63.1200E0     236.60E0
     64.0300E0     239.63E0
     64.6200E0     241.50E0
     65.4900E0     244.48E0
     66.0300E0     246.40E0
     66.8900E0     249.35E0
     67.4200E0     251.32E0
     68.2300E0     254.22E0
     68.7700E0     256.24E0
     69.5900E0     259.11E0
     70.1100E0     261.18E0
     70.8600E0     264.02E0
     71.4300E0     266.13E0
     72.1600E0     268.94E0
     72.7000E0     271.09E0
     73.4000E0     273.87E0
     73.9300E0     276.08E0
     74.6000E0     278.83E0
     75.1600E0     281.08E0
     75.8200E0     283.81E0
     76.3400E0     286.11E0
     76.9800E0     288.81E0
     77.4800E0     291.08E0
     78.0800E0     293.75E0
     78.6000E0     295.99E0
     79.1700E0     298.64E0
     79.6200E0     300.84E0
     79.8800E0     302.02E0
     80.1900E0     303.48E0
     80.6600E0     305.65E0
     81.2200E0     308.27E0
     81.6600E0     310.41E0
     82.1600E0     313.01E0
     82.5900E0     315.12E0
     83.1400E0     317.71E0
     83.5000E0     319.79E0
     84.0000E0     322.36E0
     84.4000E0     324.42E0
     84.8900E0     326.98E0
     85.2600E0     329.01E0
     85.7400E0     331.56E0
     86.0700E0     333.56E0
     86.5400E0     336.10E0
     86.8900E0     338.08E0
     87.3200E0     340.60E0
     87.6500E0     342.57E0
     88.1000E0     345.08E0
     88.4300E0     347.02E0
     88.8300E0     349.52E0
     89.1200E0     351.44E0
     89.5400E0     353.93E0
     89.8500E0     355.83E0
     90.2500E0     358.32E0
     90.5500E0     360.20E0
     90.9300E0     362.67E0
     91.2000E0     364.53E0
     91.5500E0     367.00E0
     92.2000E0     371.30E0
"""
_KIRBY2_CERTIFIED = {"b1": "1.6745063063E+00", "b2": "-1.3927397867E-01", "b3": "2.5961181191E-03", "b4": "-1.7241811870E-03", "b5": "2.1664802578E-05"}
_KIRBY2_START1 = {"b1": 2, "b2": -0.1, "b3": 0.003, "b4": -0.001, "b5": 0.00001}
_KIRBY2_START2 = {"b1": 1.5, "b2": -0.15, "b3": 0.0025, "b4": -0.0015, "b5": 0.00002}
_KIRBY2_RSS = "3.9050739624E+00"

_MGH17_DATA = """\
      8.440000E-01    0.000000E+00
      9.080000E-01    1.000000E+01
      9.320000E-01    2.000000E+01
      9.360000E-01    3.000000E+01
      9.250000E-01    4.000000E+01
      9.080000E-01    5.000000E+01
      8.810000E-01    6.000000E+01
      8.500000E-01    7.000000E+01
      8.180000E-01    8.000000E+01
      7.840000E-01    9.000000E+01
      7.510000E-01    1.000000E+02
      7.180000E-01    1.100000E+02
      6.850000E-01    1.200000E+02
      6.580000E-01    1.300000E+02
      6.280000E-01    1.400000E+02
      6.030000E-01    1.500000E+02
      5.800000E-01    1.600000E+02
      5.580000E-01    1.700000E+02
      5.380000E-01    1.800000E+02
      5.220000E-01    1.900000E+02
      5.060000E-01    2.000000E+02
      4.900000E-01    2.100000E+02
      4.780000E-01    2.200000E+02
      4.670000E-01    2.300000E+02
      4.570000E-01    2.400000E+02
      4.480000E-01    2.500000E+02
      4.380000E-01    2.600000E+02
      4.310000E-01    2.700000E+02
      4.240000E-01    2.800000E+02
      4.200000E-01    2.900000E+02
      4.140000E-01    3.000000E+02
      4.110000E-01    3.100000E+02
      4.060000E-01    3.200000E+02
"""
_MGH17_CERTIFIED = {"b1": "3.7541005211E-01", "b2": "1.9358469127E+00", "b3": "-1.4646871366E+00", "b4": "1.2867534640E-02", "b5": "2.2122699662E-02"}
_MGH17_START1 = {"b1": 50, "b2": 150, "b3": -100, "b4": 1, "b5": 2}
_MGH17_START2 = {"b1": 0.5, "b2": 1.5, "b3": -1, "b4": 0.01, "b5": 0.02}
_MGH17_RSS = "5.4648946975E-05"

_LANCZOS3_DATA = """\
       2.5134E+00  0.00000E+00
       2.0443E+00  5.00000E-02
       1.6684E+00  1.00000E-01
       1.3664E+00  1.50000E-01
       1.1232E+00  2.00000E-01
       0.9269E+00  2.50000E-01
       0.7679E+00  3.00000E-01
       0.6389E+00  3.50000E-01
       0.5338E+00  4.00000E-01
       0.4479E+00  4.50000E-01
       0.3776E+00  5.00000E-01
       0.3197E+00  5.50000E-01
       0.2720E+00  6.00000E-01
       0.2325E+00  6.50000E-01
       0.1997E+00  7.00000E-01
       0.1723E+00  7.50000E-01
       0.1493E+00  8.00000E-01
       0.1301E+00  8.50000E-01
       0.1138E+00  9.00000E-01
       0.1000E+00  9.50000E-01
       0.0883E+00  1.00000E+00
       0.0783E+00  1.05000E+00
       0.0698E+00  1.10000E+00
       0.0624E+00  1.15000E+00
"""
_LANCZOS2_DATA = """\
       2.51340E+00  0.00000E+00
       2.04433E+00  5.00000E-02
       1.66840E+00  1.00000E-01
       1.36642E+00  1.50000E-01
       1.12323E+00  2.00000E-01
       9.26890E-01  2.50000E-01
       7.67934E-01  3.00000E-01
       6.38878E-01  3.50000E-01
       5.33784E-01  4.00000E-01
       4.47936E-01  4.50000E-01
       3.77585E-01  5.00000E-01
       3.19739E-01  5.50000E-01
       2.72013E-01  6.00000E-01
       2.32497E-01  6.50000E-01
       1.99659E-01  7.00000E-01
       1.72270E-01  7.50000E-01
       1.49341E-01  8.00000E-01
       1.30070E-01  8.50000E-01
       1.13812E-01  9.00000E-01
       1.00042E-01  9.50000E-01
       8.83321E-02  1.00000E+00
       7.83354E-02  1.05000E+00
       6.97669E-02  1.10000E+00
       6.23931E-02  1.15000E+00
"""
_LANCZOS_START1 = {"b1": 1.2, "b2": 0.3, "b3": 5.6, "b4": 5.5, "b5": 6.5, "b6": 7.6}
_LANCZOS_START2 = {"b1": 0.5, "b2": 0.7, "b3": 3.6, "b4": 4.2, "b5": 4, "b6": 6.3}
_LANCZOS3_CERTIFIED = {"b1": "8.6816414977E-02", "b2": "9.5498101505E-01", "b3": "8.4400777463E-01", "b4": "2.9515951832E+00", "b5": "1.5825685901E+00", "b6": "4.9863565084E+00"}
_LANCZOS3_RSS = "1.6117193594E-08"
_LANCZOS2_CERTIFIED = {"b1": "9.6251029939E-02", "b2": "1.0057332849E+00", "b3": "8.6424689056E-01", "b4": "3.0078283915E+00", "b5": "1.5529016879E+00", "b6": "5.0028798100E+00"}
_LANCZOS2_RSS = "2.2299428125E-11"
# the rates ordered by disjoint ranges, b2 < b4 < b6 (the three terms can be swapped)
_LANCZOS_BOX = {"b1": (0.0, 5.0), "b2": (0.0, 2.0), "b3": (0.0, 5.0), "b4": (2.0, 4.5),
                "b5": (0.0, 5.0), "b6": (4.5, 8.0)}


@dataclass(frozen=True)
class Problem:
    name: str
    model: object
    data_text: str
    certified: dict          # parameter -> decimal text
    rss: str                 # certified residual sum of squares, decimal text
    start1: dict
    start2: dict
    box: dict                # parameter -> (lo, hi)

    def columns(self) -> tuple[list[str], list[str]]:
        """(y, x) as NIST's decimal text."""
        rows = [line.split() for line in self.data_text.splitlines() if line.strip()]
        return [r[0] for r in rows], [r[1] for r in rows]

    def data(self, exact: bool = False) -> Data:
        y, x = self.columns()
        if exact:
            return Data({"x": [Decimal(v) for v in x]}, y=[Decimal(v) for v in y],
                        error=Decimal(1))
        return Data({"x": np.array([float(v) for v in x])},
                    y=np.array([float(v) for v in y]), error=1.0)

    @property
    def certified_point(self) -> np.ndarray:
        return np.array([float(self.certified[p]) for p in self.model.params])

    @property
    def n(self) -> int:
        return len(self.columns()[0])


def certified_rss_interval(text: str) -> tuple[float, float]:
    """The certified value as printed (11 significant digits) +- half a unit of its last
    digit, as floats rounded outward (a little wider than the real interval)."""
    d = Decimal(text)
    half = Decimal(1).scaleb(d.adjusted() - (len(d.as_tuple().digits) - 1)) / 2
    lo, hi = float(d - half), float(d + half)
    return float(np.nextafter(lo, -np.inf)), float(np.nextafter(hi, np.inf))


PROBLEMS = [
    Problem("MGH09", mgh09, _MGH09_DATA, _MGH09_CERTIFIED, _MGH09_RSS, _MGH09_START1,
            _MGH09_START2, {"b1": (0.0, 1.0), "b2": (0.0, 1.0), "b3": (0.0, 1.0),
                            "b4": (0.0, 1.0)}),
    Problem("BoxBOD", exp_rise, _BOXBOD_DATA, _BOXBOD_CERTIFIED, _BOXBOD_RSS, _BOXBOD_START1,
            _BOXBOD_START2, {"b1": (0.0, 1000.0), "b2": (0.0, 10.0)}),
    Problem("Misra1a", exp_rise, _MISRA1A_DATA, _MISRA1A_CERTIFIED, _MISRA1A_RSS,
            _MISRA1A_START1, _MISRA1A_START2, {"b1": (0.0, 1000.0), "b2": (0.0, 0.01)}),
    Problem("Thurber", thurber, _THURBER_DATA, _THURBER_CERTIFIED, _THURBER_RSS,
            _THURBER_START1, _THURBER_START2,
            {"b1": (0.0, 2000.0), "b2": (0.0, 3000.0), "b3": (0.0, 1000.0), "b4": (0.0, 150.0),
             "b5": (0.0, 2.0), "b6": (0.0, 1.0), "b7": (0.0, 0.1)}),
    Problem("Kirby2", kirby2, _KIRBY2_DATA, _KIRBY2_CERTIFIED, _KIRBY2_RSS, _KIRBY2_START1,
            _KIRBY2_START2, {"b1": (0.0, 4.0), "b2": (-0.3, 0.0), "b3": (0.0, 0.006),
                             "b4": (-0.003, 0.0), "b5": (0.0, 4e-5)}),
    Problem("MGH17", mgh17, _MGH17_DATA, _MGH17_CERTIFIED, _MGH17_RSS, _MGH17_START1,
            _MGH17_START2, {"b1": (0.0, 1.0), "b2": (0.0, 3.0), "b3": (-3.0, 0.0),
                            "b4": (0.0, 0.05), "b5": (0.0, 0.05)}),
    Problem("Lanczos3", lanczos, _LANCZOS3_DATA, _LANCZOS3_CERTIFIED, _LANCZOS3_RSS,
            _LANCZOS_START1, _LANCZOS_START2, _LANCZOS_BOX),
    Problem("Lanczos2", lanczos, _LANCZOS2_DATA, _LANCZOS2_CERTIFIED, _LANCZOS2_RSS,
            _LANCZOS_START1, _LANCZOS_START2, _LANCZOS_BOX),
]


def problem(name: str) -> Problem:
    for p in PROBLEMS:
        if p.name.lower() == name.lower():
            return p
    raise KeyError(name)
