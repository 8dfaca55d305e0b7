"""The acceleration filter runs in railbridge's compiled loop (railbridge.post.filter_kernels):
the same numbers as scipy.signal.sosfiltfilt bit for bit, its design (scipy.signal.butter,
sosfilt_zi) kept on disk; and histories.nc written without xarray reads back as the dataset
xarray writes.

Bit identity with scipy is what lets every envelope row keep its value: the compiled loop
does scipy's operations in scipy's order (transposed direct form II, odd padding, initial
states scaled by the end samples), without fastmath.  Measured on x86-64; on a machine whose
compilers fuse multiply-adds differently the two could differ in the last bit, and this
test would say so.
"""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
import scipy.signal

from railbridge.post import filters
from railbridge.post.filters import corner_frequency, design, lowpass, lowpass_batch

CASES = [(30.0, 1e-3), (45.3, 1e-3), (30.0, 5e-4), (30.0, 2.5e-4), (60.0, 2e-3), (33.33, 1e-3)]


def _scipy(x, dt, fc):
    sos = scipy.signal.butter(filters.FILTER_ORDER, corner_frequency(fc), btype="low", fs=1 / dt, output="sos")
    return scipy.signal.sosfiltfilt(sos, x, axis=0)


@pytest.mark.parametrize("fc, dt", CASES)
def test_lowpass_is_scipys_bit_for_bit(fc, dt):
    rng = np.random.default_rng(int(fc * 100))
    spec = design(fc, dt)
    sos = scipy.signal.butter(filters.FILTER_ORDER, corner_frequency(fc), btype="low", fs=1 / dt, output="sos")
    np.testing.assert_array_equal(spec.sos, sos)
    np.testing.assert_array_equal(spec.zi, scipy.signal.sosfilt_zi(sos))
    for n in (28, 29, 100, 7000, 12345):
        for cols in (1, 3, 17):
            x = rng.standard_normal((n, cols)) * 10 ** rng.uniform(-3, 3)
            np.testing.assert_array_equal(lowpass(x, dt, fc), _scipy(x, dt, fc), err_msg=f"{n} x {cols}")
    x = rng.standard_normal(5000)  # one record, 1-D
    np.testing.assert_array_equal(lowpass(x, dt, fc), _scipy(x, dt, fc))


def test_short_records_and_a_cutoff_at_nyquist_are_returned_as_they_are(caplog):
    x = np.arange(27.0)[:, None]
    np.testing.assert_array_equal(lowpass(x, 1e-3, 30.0), x)  # no longer than the padding
    y = np.random.default_rng(0).standard_normal((100, 2))
    np.testing.assert_array_equal(lowpass(y, 0.01, 40.0), y)  # corner beyond 0.95 x Nyquist
    assert "Nyquist" in caplog.text


def test_a_batch_is_each_record_filtered_alone():
    rng = np.random.default_rng(1)
    xs = [rng.standard_normal((n, 2)) for n in (30, 5000, 7000, 20, 6999)]
    for x, y in zip(xs, lowpass_batch(xs, 1e-3, 30.0)):
        np.testing.assert_array_equal(y, lowpass(x, 1e-3, 30.0))


def test_the_design_is_read_from_disk_without_scipy_signal(tmp_path):
    """A fresh process with the design on disk (NUMBA_CACHE_DIR: where it is kept) filters
    without importing scipy.signal, and gets the same numbers; a damaged cache file is
    ignored (the design is made again)."""
    code = ("import sys, json, numpy as np\n"
            "from railbridge.post.filters import lowpass\n"
            "y = lowpass(np.sin(np.arange(3000) * 0.3)[:, None], 1e-3, 31.5)\n"
            "print(json.dumps([float(y.sum()).hex(), 'scipy.signal' in sys.modules]))\n")
    env = {"NUMBA_CACHE_DIR": str(tmp_path), "PATH": "", "HOME": str(tmp_path)}

    def fresh():
        p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=120)
        assert p.returncode == 0, p.stderr
        return json.loads(p.stdout.strip().splitlines()[-1])

    first, designed = fresh()
    assert designed  # no cache yet: scipy designs it
    assert list(tmp_path.glob("butter-*.npy"))
    again, loaded = fresh()
    assert again == first and not loaded
    for f in tmp_path.glob("butter-*.npy"):
        f.write_bytes(b"not a design")
    damaged, designed = fresh()
    assert damaged == first and designed


def test_histories_written_without_xarray_read_back_as_xarrays_file(tmp_path):
    """write_histories (scipy.io) against xarray's own netCDF writer of the same dataset: the
    same variables, dimensions, types, attributes and values once read back."""
    import xarray as xr

    from railbridge.io.histories_file import HistoriesFile, histories_dataset, read_histories, write_histories
    from test_results_io import fake_run

    runs = [fake_run(250.0, 11), fake_run(255.0, 9)]
    ds = histories_dataset(runs, {"title": "t", "histories": "governing", "meta": [1, 2]})
    ds.attrs = {k: (json.dumps(v) if isinstance(v, (dict, list, tuple, bool)) or v is None else v)
                for k, v in ds.attrs.items()}
    ds.to_netcdf(tmp_path / "xr.nc", engine="scipy")
    write_histories(tmp_path / "rb.nc", runs, {"title": "t", "histories": "governing", "meta": [1, 2]})
    a, b = read_histories(tmp_path / "xr.nc"), read_histories(tmp_path / "rb.nc")
    assert sorted(a.variables) == sorted(b.variables) and sorted(a.coords) == sorted(b.coords)
    for k in a.variables:
        assert a[k].dims == b[k].dims and a[k].dtype == b[k].dtype and a[k].attrs == b[k].attrs, k
        np.testing.assert_array_equal(a[k].values, b[k].values, err_msg=k)
    assert a.attrs == b.attrs and dict(a.sizes) == dict(b.sizes)
    assert isinstance(a, xr.Dataset)
    # the figures' reader (no xarray) sees the same numbers
    h = HistoriesFile(tmp_path / "rb.nc")
    assert h.points == list(a["point"].values) and h.speeds.tolist() == [250.0, 255.0]
    n = int(a["n_steps"].sel(speed_kmh=255.0)) + 1
    np.testing.assert_array_equal(h.of_speed("displacement", 255.0, h.points[0]),
                                  a["displacement"].sel(speed_kmh=255.0, point=h.points[0]).values[:n])
    assert h.attrs["dt"] == a.attrs["dt"] and h.attrs["title"] == "t"
