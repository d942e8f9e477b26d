"""The host IMU: noise statistics, bias, sample-and-hold, filter step
response, determinism per seed, and the measured jerk in a closed-loop run."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from shipped_runs import SCENARIOS

from acc_sumo.scenario import ScenarioError, load_scenario
from acc_sumo.sensors.imu import IMU_SEED_STREAM, IdealImu, Imu, ImuSettings, make_imu
from acc_sumo.simulation import SimulationSettings, run_scenario

DT_S = 0.05
NOISE_ONLY = ImuSettings(bias_sigma_mps2=0.0, filter_time_constant_s=0.0)


def read_series(imu: Imu | IdealImu, a_true: np.ndarray, dt_s: float = DT_S) -> np.ndarray:
    return np.array([imu.read(k * dt_s, float(a)) for k, a in enumerate(a_true)])


def test_white_noise_has_the_set_sigma_and_no_mean() -> None:
    imu = Imu(NOISE_ONLY, seed=3)
    error = read_series(imu, np.full(4000, 1.0)) - 1.0
    assert np.mean(error) == pytest.approx(0.0, abs=4 * 0.05 / math.sqrt(4000))
    assert np.std(error) == pytest.approx(0.05, rel=0.05)
    # Independent from one control step to the next (the reading is the newest sample).
    assert abs(np.corrcoef(error[1:], error[:-1])[0, 1]) < 0.05


def test_each_sample_takes_the_next_scalar_draw_of_the_imus_own_stream() -> None:
    """The noise is drawn in blocks (speed), yet every sample gets the very value one scalar
    ``normal`` draw per sample would give, across block boundaries."""
    imu = Imu(NOISE_ONLY, seed=5)
    readings = read_series(imu, np.full(400, 1.0))  # 1,996 samples at 100 Hz: 7 blocks
    rng = np.random.default_rng([5, IMU_SEED_STREAM])
    bias = float(rng.normal(0.0, 0.0))
    draws = [float(rng.normal(0.0, NOISE_ONLY.noise_sigma_mps2)) for _ in range(5 * 400)]
    # the first reading takes sample 0, each later one samples 5k-4 .. 5k and shows 5k
    expected = [1.0 + bias + draws[5 * k] for k in range(400)]
    assert readings.tolist() == expected


def test_bias_is_constant_within_a_run_and_spread_over_seeds() -> None:
    settings = ImuSettings(noise_sigma_mps2=0.0, filter_time_constant_s=0.0)
    imu = Imu(settings, seed=5)
    readings = read_series(imu, np.full(100, -2.0))
    assert np.ptp(readings) == 0.0
    assert readings[0] == pytest.approx(-2.0 + imu._bias)
    biases = [Imu(settings, seed=s)._bias for s in range(400)]
    assert np.mean(biases) == pytest.approx(0.0, abs=4 * 0.02 / 20)
    assert np.std(biases) == pytest.approx(0.02, rel=0.1)


def test_filter_step_response_is_first_order_with_its_time_constant() -> None:
    settings = ImuSettings(noise_sigma_mps2=0.0, bias_sigma_mps2=0.0, sample_period_s=0.01)
    imu = Imu(settings, seed=1)
    imu.read(0.0, 0.0)
    t = np.arange(1, 41) * 0.01
    out = np.array([imu.read(float(tk), 1.0) for tk in t])
    # The truth ramps linearly over the first 10 ms (known only at control steps); after that
    # the low-pass is exactly exponential with tau = 0.05 s.
    after = t >= 0.02
    ratio = (1.0 - out[after][1:]) / (1.0 - out[after][:-1])
    assert ratio == pytest.approx(math.exp(-0.01 / 0.05), rel=1e-9)
    # From the first sample (t = 0, a = 0) each 10 ms sample of a = 1 closes 1 - alpha of the
    # remaining gap: one time constant after the step the output is 1 - 1/e.
    assert out[4] == pytest.approx(1.0 - math.exp(-1.0), rel=1e-9)  # t = 0.05 s
    assert out[-1] == pytest.approx(1.0, abs=0.01)


def test_filter_reduces_the_noise_as_designed() -> None:
    settings = ImuSettings(bias_sigma_mps2=0.0)
    error = read_series(Imu(settings, seed=2), np.zeros(4000))
    alpha = settings.filter_gain
    assert np.std(error) == pytest.approx(0.05 * math.sqrt(alpha / (2 - alpha)), rel=0.1)


def test_sample_and_hold_when_the_imu_is_slower_than_the_control_period() -> None:
    settings = ImuSettings(
        sample_period_s=0.1, noise_sigma_mps2=0.0, bias_sigma_mps2=0.0, filter_time_constant_s=0.0
    )
    ramp = np.arange(20) * 0.1  # a_true = 2 t
    out = read_series(Imu(settings, seed=0), ramp)
    assert np.array_equal(out[1::2], out[0:-1:2]), "not held over the odd control steps"
    assert out[::2] == pytest.approx(ramp[::2])


def test_same_seed_same_readings_and_reset_restarts_the_stream() -> None:
    a = np.sin(np.arange(200) * 0.1)
    first = read_series(Imu(ImuSettings(), seed=7), a)
    imu = Imu(ImuSettings(), seed=7)
    assert np.array_equal(read_series(imu, a), first)
    imu.reset()
    assert np.array_equal(read_series(imu, a), first)
    assert not np.array_equal(read_series(Imu(ImuSettings(), seed=8), a), first)


def test_ideal_imu_and_the_choice_per_sensing() -> None:
    assert IdealImu().read(1.0, 0.37) == 0.37
    assert isinstance(make_imu("ideal", ImuSettings(), 1), IdealImu)
    assert isinstance(make_imu("fusion", ImuSettings(), 1), Imu)


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("sample_period_s", 0.0),
        ("noise_sigma_mps2", -0.1),
        ("bias_sigma_mps2", math.nan),
        ("filter_time_constant_s", -1.0),
    ],
)
def test_rejects_bad_settings(field: str, value: float) -> None:
    with pytest.raises(ValueError, match=field):
        ImuSettings(**{field: value})


def test_scenario_file_sets_the_imu_and_names_a_bad_key(tmp_path) -> None:
    text = TABLE3.read_text(encoding="utf-8")
    good = tmp_path / "imu.toml"
    good.write_text(text + "\n[sensors.imu]\nsample_period_s = 0.1\nnoise_sigma_mps2 = 0.1\n")
    imu = load_scenario(good).sensors.imu
    assert (imu.sample_period_s, imu.noise_sigma_mps2) == (0.1, 0.1)
    assert imu.bias_sigma_mps2 == ImuSettings().bias_sigma_mps2
    bad = tmp_path / "bad.toml"
    bad.write_text(text + "\n[sensors.imu]\nnoise_sigma = 0.1\n")
    with pytest.raises(ScenarioError, match=r"bad\.toml.*sensors\.imu\.noise_sigma"):
        load_scenario(bad)


# --- in the loop (real SUMO) ----------------------------------------------------------------------

TABLE3 = SCENARIOS / "stop_and_go/paper_table3.toml"


@pytest.fixture(scope="module")
def table3_runs():
    """The Table 3 scenario with fusion sensing (noisy IMU), each controller, seed 1 and 2."""
    scenario = load_scenario(TABLE3)
    return {
        (controller, seed): run_scenario(
            replace(scenario, seed=seed), SimulationSettings(controller=controller)
        )
        for controller in ("lqr", "constant", "dynamic")
        for seed in (1, 2)
    }


def test_noisy_imu_does_not_destabilise_the_loop(table3_runs) -> None:
    for (controller, seed), result in table3_runs.items():
        m = result.metrics
        assert not m["collision"], f"{controller} seed {seed} collided"
        assert m["min_gap_m"] > 2.0, f"{controller} seed {seed}: {m['min_gap_m']:.2f} m"
        assert m["final_speed_mps"] < 0.1, f"{controller} seed {seed} did not stop"


def test_measured_acceleration_is_recorded_and_its_jerk_reported(table3_runs) -> None:
    result = table3_runs[("dynamic", 1)]
    trace, m = result.trace, result.metrics
    error = trace["a_ego_meas_mps2"] - trace["a_ego_mps2"]
    assert 0.0 < float(error.std()) < 0.1, "the IMU reads the truth, or something else"
    assert m["max_abs_jerk_meas_mps3"] == pytest.approx(trace["jerk_meas_mps3"].abs().max())
    assert m["average_abs_jerk_meas_mps3"] > 0.0
    assert m["max_abs_jerk_mps3"] is not None and m["average_abs_jerk_mps3"] is not None
    # Same seed, same measured readings (the IMU is seeded from the scenario seed).
    again = run_scenario(load_scenario(TABLE3), SimulationSettings(controller="dynamic"))
    assert np.array_equal(again.trace["a_ego_meas_mps2"], trace["a_ego_meas_mps2"])


def test_ideal_sensing_reads_the_true_acceleration() -> None:
    scenario = replace(load_scenario(TABLE3), duration_s=3.0)
    result = run_scenario(scenario, SimulationSettings(controller="lqr", sensors="ideal"))
    trace = result.trace
    assert np.array_equal(trace["a_ego_meas_mps2"], trace["a_ego_mps2"])
    assert result.metrics["max_abs_jerk_meas_mps3"] == pytest.approx(
        result.metrics["max_abs_jerk_mps3"]
    )
