"""Settings of the simulated radar and camera (paper Sec. 3).

The paper names its sensors (a Delphi ESR radar and a Mobileye ME560 camera) but gives none of
their noise, dropout or latency figures. The defaults below are a
realistic default profile built from the kind of figures those sensors' datasheets publish; each
field's docstring states its unit and the reason for its default. Vary the profile with
``dataclasses.replace``; a scenario file sets fields by name in ``[sensors]``,
``[sensors.radar]`` and ``[sensors.camera]``.

Frames: +x forward, +y to the left (see ``acc_sumo.sensors.types``). A sensor's mounting point is
given in the vehicle frame (origin at the ego front bumper, on the centre line); every reading is
in the sensor's own frame, so ``x_sensor = x_vehicle - mount_x_m``.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from types import MappingProxyType

from acc_sumo.checks import check_finite, require, require_probability
from acc_sumo.sensors.imu import ImuSettings

FUSION_RULES = ("highway", "paper")
"""Values of ``SensorSettings.fusion_rule``: the highway rule (default) or the paper's Eq. (8)."""

__all__ = [
    "FUSION_RULES",
    "WEATHER_FACTORS",
    "CameraSettings",
    "RadarSettings",
    "SensorSettings",
    "WeatherFactors",
    "camera_for_weather",
    "radar_for_weather",
]


@dataclass(frozen=True)
class RadarSettings:
    """The millimetre-wave radar (Delphi ESR-like): accurate range and range rate, poor lateral.

    Coverage is the union of two cones, as on the ESR: a long-range cone
    (``range_m``, ``fov_deg``) and a wide mid-range cone (``mid_range_m``, ``mid_fov_deg``).
    """

    period_s: float = 0.05
    """Cycle time of the track output (s). The ESR sends its track list at 20 Hz (50 ms)."""
    latency_s: float = 0.05
    """Delay from sensing to reception by the controller (s): one radar cycle of internal
    tracking plus CAN transfer, the order of magnitude quoted for the ESR."""
    slots: int = 64
    """Number of track slots sent each cycle. The ESR sends 64 track messages every cycle; the
    slots without an object carry "No Target" with a range rate of 81.91 m/s."""
    range_m: float = 174.0
    """Maximum range of the long-range cone (m). ESR long-range mode: 174 m."""
    fov_deg: float = 20.0
    """Full horizontal field of view of the long-range cone (deg). ESR long-range mode: +-10 deg."""
    mid_range_m: float = 60.0
    """Maximum range of the mid-range cone (m). ESR mid-range mode: 60 m. 0 disables it."""
    mid_fov_deg: float = 90.0
    """Full horizontal field of view of the mid-range cone (deg). ESR mid-range mode: +-45 deg."""
    range_sigma_m: float = 0.25
    """Standard deviation of the range noise (m). ESR datasheet accuracy: +-0.5 m, read as
    about 2 sigma."""
    noise_time_constant_s: float = 0.5
    """Correlation time of the range, range-rate and azimuth errors (s): the ESR reports
    tracker outputs, whose error is smooth over a few cycles (see ``sensors/noise.py``)."""
    range_rate_sigma_mps: float = 0.12
    """Standard deviation of the range-rate noise (m/s). ESR datasheet accuracy: +-0.12 m/s.
    Applied to the reported longitudinal relative speed."""
    azimuth_sigma_deg: float = 0.25
    """Standard deviation of the azimuth noise (deg). ESR long-range angle accuracy: +-0.5 deg,
    read as about 2 sigma like the range accuracy above. The lateral error it causes grows with
    range (0.65 m sigma at 150 m): the radar's poor lateral. The paper's low-speed scenario
    files keep 0.5 deg (see docs/decisions.md, "Radar azimuth noise: +-0.5 deg read as
    2 sigma")."""
    lateral_bias_sigma_m: float = 0.5
    """Stationary standard deviation of a slowly varying lateral wander of each track (m).

    The ESR's tracker lets a track's lateral position drift across the target's rear (the
    reflection point wanders); modelled as an AR(1) process per track, started from its
    stationary distribution. 0.5 m is about half a car's half-width, enough to make radar-only
    lane assignment unreliable, as the paper observes."""
    wander_reference_width_m: float = 1.8
    """Width of an object that shows the full lateral wander (m): a car's. A narrower object
    wanders in proportion to its width (the wander is the reflection point moving across the
    target's rear, and a 0.3 m pole or a person has little rear to move across); a wider one
    no more. 0: every object wanders by ``lateral_bias_sigma_m`` (the paper's low-speed
    scenario files use it)."""
    lateral_bias_time_constant_s: float = 1.0
    """Correlation time of the lateral wander (s): the AR(1) coefficient is exp(-dt / tau).
    Chosen so the wander is slow against the radar cycle (20 cycles) yet changes within a
    manoeuvre."""
    detection_probability: float = 0.95
    """Probability that an object inside the coverage is reported in a given cycle (per object,
    per cycle, independent). A missed object leaves its slot empty for that cycle."""
    frame_loss_probability: float = 0.02
    """Probability that a whole cycle's frame is lost on the way (CAN overrun): the paper names
    frame loss as a reason for its Eq. (5) prediction. 2 % is a rare but visible loss."""
    id_change_probability: float = 0.01
    """Probability, per track per cycle, that the radar re-initialises a track: the same object
    continues under a new id drawn from the free slots (the paper's "change in target ID").
    1 % is about one change per object every 5 s at 20 Hz."""
    clutter_spacing_m: float = 40.0
    """Distance between roadside poles (guard-rail posts, lamp posts, trees) along the road (m);
    the radar reports them, the camera does not. 0 disables the clutter. 40 m is a typical
    highway lamp-post spacing."""
    clutter_lateral_m: float = -3.0
    """Lateral offset of the line of poles from the ego centre (m, negative: right). -3 m is
    just beyond the right edge of a 3.5 m lane for an ego driving at its centre."""
    mount_x_m: float = 0.0
    """Longitudinal position of the radar in the vehicle frame (m, from the front bumper,
    positive forward). The ESR sits behind the front bumper fascia: 0."""
    mount_y_m: float = 0.0
    """Lateral position of the radar in the vehicle frame (m, positive left): on the centre
    line."""

    def __post_init__(self) -> None:
        check_finite(self)
        require(self.period_s > 0.0, self, "period_s", "> 0")
        require(self.latency_s >= 0.0, self, "latency_s", ">= 0")
        require(
            isinstance(self.slots, int) and not isinstance(self.slots, bool) and self.slots >= 1,
            self,
            "slots",
            "an integer >= 1",
        )
        require(self.range_m > 0.0, self, "range_m", "> 0")
        require(0.0 < self.fov_deg < 360.0, self, "fov_deg", "in (0, 360)")
        require(self.mid_range_m >= 0.0, self, "mid_range_m", ">= 0")
        require(0.0 <= self.mid_fov_deg < 360.0, self, "mid_fov_deg", "in [0, 360)")
        require(self.range_sigma_m >= 0.0, self, "range_sigma_m", ">= 0")
        require(self.range_rate_sigma_mps >= 0.0, self, "range_rate_sigma_mps", ">= 0")
        require(self.azimuth_sigma_deg >= 0.0, self, "azimuth_sigma_deg", ">= 0")
        require(self.lateral_bias_sigma_m >= 0.0, self, "lateral_bias_sigma_m", ">= 0")
        require(self.wander_reference_width_m >= 0.0, self, "wander_reference_width_m", ">= 0")
        require(self.noise_time_constant_s >= 0.0, self, "noise_time_constant_s", ">= 0")
        require(
            self.lateral_bias_time_constant_s > 0.0, self, "lateral_bias_time_constant_s", "> 0"
        )
        require_probability(self, "detection_probability")
        require_probability(self, "frame_loss_probability")
        require_probability(self, "id_change_probability")
        require(self.clutter_spacing_m >= 0.0, self, "clutter_spacing_m", ">= 0 (0 disables)")


@dataclass(frozen=True)
class CameraSettings:
    """The mono camera (Mobileye ME560-like): accurate lateral and class, vehicles and
    pedestrians only, longitudinal error growing with distance."""

    period_s: float = 1.0 / 15.0
    """Cycle time of the object output (s). Mobileye units send their obstacle list at about
    15 Hz (66.7 ms)."""
    latency_s: float = 0.1
    """Delay from exposure to reception (s): image processing takes longer than the radar's
    tracking; about 100 ms is typical of a mono-camera ECU."""
    range_m: float = 80.0
    """Maximum range at which vehicles and pedestrians are reported (m). Mobileye datasheets
    quote vehicle detection to about 80-100 m for ACC use; 80 m is the conservative end."""
    fov_deg: float = 38.0
    """Full horizontal field of view (deg). The ME560's lens: 38 deg."""
    long_sigma_fraction: float = 0.05
    """Longitudinal noise as a fraction of the distance: sigma = max(floor, fraction * x).
    A mono camera infers range from image size and height, so its error is proportional to
    range; Mobileye quotes about 5 % at 45 m."""
    long_sigma_floor_m: float = 0.2
    """Smallest longitudinal noise standard deviation (m), reached at short range (4 m with
    the default fraction)."""
    lat_sigma_m: float = 0.1
    """Standard deviation of the lateral noise (m): the camera's strength, a pixel-accurate
    bearing of the target's rear edges."""
    noise_time_constant_s: float = 2.0
    """Correlation time of the camera's errors (s): monocular range comes from the target's
    image size and the road-plane prior, so its error is a slowly varying scale error."""
    vx_sigma_mps: float = 0.5
    """Standard deviation of the relative-speed noise (m/s): the camera differentiates its own
    range estimate, so its speed is poorer than the radar's Doppler."""
    detection_probability: float = 0.97
    """Probability that a visible vehicle or pedestrian is reported in a cycle (per object, per
    cycle). Mobileye's classifier is reliable in daylight; 3 % misses."""
    frame_loss_probability: float = 0.02
    """Probability that a cycle's frame is lost on the way (CAN), as for the radar."""
    mount_x_m: float = -1.5
    """Longitudinal position of the camera in the vehicle frame (m, from the front bumper):
    behind the windscreen, 1.5 m behind the bumper, so its readings are 1.5 m longer than the
    bumper-to-rear gap (the coordinate transform of Section 3 removes it)."""
    mount_y_m: float = 0.0
    """Lateral position of the camera in the vehicle frame (m, positive left): at the mirror,
    on the centre line."""

    def __post_init__(self) -> None:
        check_finite(self)
        require(self.period_s > 0.0, self, "period_s", "> 0")
        require(self.latency_s >= 0.0, self, "latency_s", ">= 0")
        require(self.range_m > 0.0, self, "range_m", "> 0")
        require(0.0 < self.fov_deg < 180.0, self, "fov_deg", "in (0, 180)")
        require(self.long_sigma_fraction >= 0.0, self, "long_sigma_fraction", ">= 0")
        require(self.long_sigma_floor_m >= 0.0, self, "long_sigma_floor_m", ">= 0")
        require(self.lat_sigma_m >= 0.0, self, "lat_sigma_m", ">= 0")
        require(self.vx_sigma_mps >= 0.0, self, "vx_sigma_mps", ">= 0")
        require(self.noise_time_constant_s >= 0.0, self, "noise_time_constant_s", ">= 0")
        require_probability(self, "detection_probability")
        require_probability(self, "frame_loss_probability")


@dataclass(frozen=True)
class WeatherFactors:
    """How one weather condition scales the sensors (multipliers; 1 = clear)."""

    camera_range: float
    """Multiplier of ``CameraSettings.range_m`` (visibility)."""
    camera_noise: float
    """Multiplier of every camera noise standard deviation (contrast)."""
    camera_detection: float
    """Multiplier of ``CameraSettings.detection_probability``."""
    radar_detection: float
    """Multiplier of ``RadarSettings.detection_probability`` (77 GHz barely notices weather)."""


WEATHER_FACTORS: MappingProxyType[str, WeatherFactors] = MappingProxyType(
    {
        # weather: camera range, camera noise, camera detection, radar detection
        "clear": WeatherFactors(1.0, 1.0, 1.0, 1.0),
        # wet windscreen and spray: a shorter, noisier view; radar attenuation in heavy rain
        "rain": WeatherFactors(0.75, 1.5, 0.90, 0.98),
        # fog: visibility is the camera's limit; millimetre waves pass through fog
        "fog": WeatherFactors(0.40, 2.0, 0.70, 1.0),
        # night: headlight reach and low contrast; the radar does not care about light
        "night": WeatherFactors(0.60, 1.5, 0.85, 1.0),
    }
)
"""Weather -> sensor degradation (the camera is hurt by light, rain and fog, paper Sec. 3).

The paper gives no figures; the table is a plausible ordering (fog worst for the camera, the
radar nearly immune), not a measurement:

=======  ============  ============  ================  ===============
weather  camera range  camera noise  camera detection  radar detection
=======  ============  ============  ================  ===============
clear    x1.00         x1.0          x1.00             x1.00
rain     x0.75         x1.5          x0.90             x0.98
fog      x0.40         x2.0          x0.70             x1.00
night    x0.60         x1.5          x0.85             x1.00
=======  ============  ============  ================  ===============
"""


@dataclass(frozen=True)
class SensorSettings:
    """The perception hardware of one run: radar, camera and the weather they see."""

    radar: RadarSettings = field(default_factory=RadarSettings)
    """Radar settings in clear weather (``[sensors.radar]``)."""
    camera: CameraSettings = field(default_factory=CameraSettings)
    """Camera settings in clear weather (``[sensors.camera]``)."""
    imu: ImuSettings = field(default_factory=ImuSettings)
    """The host's IMU, whose acceleration a_h the controllers read (``[sensors.imu]``,
    ``acc_sumo.sensors.imu``); used with any sensing but ``ideal``, which reads the plant's true
    acceleration. Not scaled by the weather."""
    weather: str = "clear"
    """One of "clear", "rain", "fog", "night"; scales the sensors by ``WEATHER_FACTORS``.
    Use ``camera_for_weather`` / ``radar_for_weather`` to get the settings the models run with."""
    long_gate_m: tuple[float, float] = (0.0, 174.0)
    """Longitudinal range gate of both preprocessing chains (m), vehicle frame. The paper's
    low-speed platform used (0, 30); the default is the radar's long range (ESR: 174 m), so that
    a car standing in the lane is confirmed by 120 m (see docs/decisions.md, "The highway
    fusion rule")."""
    lat_gate_m: tuple[float, float] = (-4.0, 4.0)
    """Lateral range gate of both chains (m). The paper used (-3, 3); +-4 m keeps the
    neighbouring lanes' cut-in candidates (3.5 m lanes) and the roadside poles at -3 m."""
    fusion_rule: str = "highway"
    """How the tracks become the target, one of ``FUSION_RULES``:

    - ``"paper"``: Section 3 exactly as the paper wrote it for its 3 m/s platform: fixed
      validity limits (0.7 m, 0.7 m, 0.3 m/s), a fixed Eq. (6) gate, and Eq. (8): an unmatched
      radar target beyond 20 m or off the +-0.8 m box is clutter. The paper's low-speed
      experiment scenarios (Table 3, Fig. 10-13) use it.
    - ``"highway"`` (default): the same chain with limits and gates that scale with each
      sensor's own noise at range, a speed check on every radar/camera pair, confirmed
      radar-only tracks kept in the ego's corridor at any range (stationary ones only after
      a lateral confirmation that rejects roadside clutter) and a plausibility guard on the
      target (``acc_sumo.sensors.highway``)."""

    def __post_init__(self) -> None:
        for name in ("long_gate_m", "lat_gate_m"):
            low, high = getattr(self, name)
            require(low < high, self, name, "an increasing [low, high] pair")
        require(isinstance(self.radar, RadarSettings), self, "radar", "a RadarSettings instance")
        require(
            isinstance(self.camera, CameraSettings), self, "camera", "a CameraSettings instance"
        )
        require(isinstance(self.imu, ImuSettings), self, "imu", "an ImuSettings instance")
        require(
            self.weather in WEATHER_FACTORS,
            self,
            "weather",
            "one of " + ", ".join(repr(name) for name in WEATHER_FACTORS),
        )
        require(
            self.fusion_rule in FUSION_RULES,
            self,
            "fusion_rule",
            "one of " + ", ".join(repr(name) for name in FUSION_RULES),
        )


def camera_for_weather(settings: SensorSettings) -> CameraSettings:
    """The camera settings degraded by ``settings.weather`` (``WEATHER_FACTORS``)."""
    factors = WEATHER_FACTORS[settings.weather]
    camera = settings.camera
    return replace(
        camera,
        range_m=camera.range_m * factors.camera_range,
        long_sigma_fraction=camera.long_sigma_fraction * factors.camera_noise,
        long_sigma_floor_m=camera.long_sigma_floor_m * factors.camera_noise,
        lat_sigma_m=camera.lat_sigma_m * factors.camera_noise,
        vx_sigma_mps=camera.vx_sigma_mps * factors.camera_noise,
        detection_probability=camera.detection_probability * factors.camera_detection,
    )


def radar_for_weather(settings: SensorSettings) -> RadarSettings:
    """The radar settings degraded by ``settings.weather`` (detection probability only)."""
    factors = WEATHER_FACTORS[settings.weather]
    radar = settings.radar
    return replace(
        radar, detection_probability=radar.detection_probability * factors.radar_detection
    )
