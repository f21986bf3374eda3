"""Renderer: one headless Vulkan device and cloudsky context for many frames."""

from __future__ import annotations

import ctypes
import math
import numbers
import operator
import threading
from typing import Any, Dict, List, Literal, Mapping, Optional, Sequence, Tuple, Union, overload

import numpy as np

from . import _native as N
from . import _settings
from ._errors import LOG_IDS, RendererClosedError, error_for

_ERROR_BYTES = 2048


def _real(where: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError(f"{where}: a number, not {type(value).__name__}")
    v = float(value)
    if not math.isfinite(v):
        raise ValueError(f"{where}: {v} is not a finite number")
    return v


def _vector(where: str, value: Any, n: int) -> Tuple[float, ...]:
    try:
        items = list(value)
    except TypeError:
        raise TypeError(f"{where}: a sequence of {n} numbers, not {type(value).__name__}") from None
    if len(items) != n:
        raise ValueError(f"{where}: {n} numbers, not {len(items)}")
    return tuple(_real(f"{where}[{i}]", v) for i, v in enumerate(items))


def _count(where: str, value: Any, lo: int, hi: int) -> int:
    if isinstance(value, bool):
        raise TypeError(f"{where}: an integer, not bool")
    try:
        v = operator.index(value)
    except TypeError:
        raise TypeError(f"{where}: an integer, not {type(value).__name__}") from None
    if not lo <= v <= hi:
        raise ValueError(f"{where}: {v} is outside {lo}..{hi}")
    return v


class Renderer:
    """A cloudsky context on its own headless Vulkan device (the first discrete GPU, else
    the first device: Mesa's lavapipe where there is no GPU), rendering frames of one size.

    It keeps the view's temporal history between :meth:`render` calls, so a sequence of
    frames converges and moves the way it does in an engine. Calls from several threads are
    serialised by a lock (one at a time); renderers are independent of each other.

    Args:
        width, height: frame size in pixels, 1..16384 each.
        preset: the preset that fills every field not in ``settings``: one of
            :func:`cloudsky.presets` ("reference", "ultra", "high", "medium", "low", "paper").
        settings: settings fields by name (:func:`cloudsky.params` lists them with their
            units and ranges), applied over the preset and validated
            (csk_settings_validate). Enum fields take numbers; switches also "on"/"off".
        validation: enable the Khronos validation layer (VK_LAYER_KHRONOS_validation, with
            synchronization validation); its messages are in :meth:`validation_messages`.
        frames_in_flight: frames the host keeps in flight, 1..8 (csk_vk_context_create_info).
        device: pick the Vulkan device whose name contains this text.
        weather_map_size: texels per side of the weather map, 256..4096 in powers of two;
            0 = 512 (csk_vk_weather_map_create_info).
        staging_bytes_per_frame: the most bytes one :meth:`update_weather` may stage, 4 per
            texel; 0 = the whole map, at most 16 MiB.
        layer_weather_maps: weather maps of their own for the cloud layers, 1..4
            (csk_vk_layer_weather_create_info): layer N reads map N when N <= this, else
            map 1, and :meth:`update_weather` with ``layer=N`` addresses it; 0 (default):
            one map that every layer reads.

    Raises:
        TypeError, ValueError: an argument of the wrong type or value (the message names it).
        CloudskyError: a subclass per csk_result: e.g. InvalidArgumentError for an unknown
            preset or setting name, OutOfRangeError for a setting outside its range,
            VulkanError when no usable Vulkan device exists.
    """

    def __init__(
        self,
        width: int,
        height: int,
        preset: str = "high",
        settings: Optional[Mapping[str, Any]] = None,
        *,
        validation: bool = False,
        frames_in_flight: int = 2,
        device: Optional[str] = None,
        weather_map_size: int = 0,
        staging_bytes_per_frame: int = 0,
        layer_weather_maps: int = 0,
    ) -> None:
        self._session: Optional[int] = None
        self._lock = threading.RLock()
        self.width = _count("width", width, 1, 16384)
        self.height = _count("height", height, 1, 16384)
        frames_in_flight = _count("frames_in_flight", frames_in_flight, 1, 8)
        weather_map_size = _count("weather_map_size", weather_map_size, 0, 1 << 31)
        staging_bytes_per_frame = _count("staging_bytes_per_frame", staging_bytes_per_frame, 0, (1 << 64) - 1)
        layer_weather_maps = _count("layer_weather_maps", layer_weather_maps, 0, N.CSK_MAX_CLOUD_LAYERS)
        if device is not None and not isinstance(device, str):
            raise TypeError(f"device: a substring of the device name, not {type(device).__name__}")
        s = _settings.build(preset, settings, "settings")
        session = N.session_p()
        error = ctypes.create_string_buffer(_ERROR_BYTES)
        r = N.pyhost_create(
            self.width,
            self.height,
            ctypes.byref(s),
            1 if validation else 0,
            frames_in_flight,
            device.encode() if device else None,
            weather_map_size,
            staging_bytes_per_frame,
            layer_weather_maps,
            ctypes.byref(session),
            error,
            _ERROR_BYTES,
        )
        if r != N.CSK_SUCCESS:
            raise error_for(r, f"Renderer: {error.value.decode(errors='replace')}")
        self._session = session.value
        self._context = N.pyhost_context(self._session)
        self._cloud = np.empty((self.height, self.width, 4), np.float32)

    # ---- life ------------------------------------------------------------------------
    def close(self) -> None:
        """Waits for the device and destroys the context, its images and the device. Any
        later call raises RendererClosedError. Closing twice is fine."""
        with self._lock:
            if self._session is not None:
                N.pyhost_destroy(self._session)
                self._session = None
                self._context = None

    @property
    def closed(self) -> bool:
        """True after :meth:`close`."""
        return self._session is None

    def __enter__(self) -> "Renderer":
        self._live("__enter__")
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()

    def __del__(self) -> None:
        try:
            self.close()
        except Exception:  # interpreter shutdown: the modules may be gone
            pass

    def __repr__(self) -> str:
        state = "closed" if self.closed else self.device_name
        return f"<cloudsky.Renderer {self.width}x{self.height} {state}>"

    def _live(self, method: str) -> int:
        if self._session is None:
            raise RendererClosedError(N.CSK_ERROR_INVALID_STATE, f"Renderer.{method}: the renderer is closed")
        return self._session

    def _log_mark(self) -> int:
        """The number of log messages so far: pass it to _fail for the messages of one call."""
        return N.pyhost_log_count(self._session) if self._session is not None else 0

    def _fail(self, code: int, message: str, mark: int) -> Exception:
        """The exception for `code`, with the last log message logged since `mark` (if any)."""
        log_id = None
        count = self._log_mark()
        if count > mark:
            out_id = ctypes.c_int32(0)
            text = N.pyhost_log_message(self._session, count - 1, ctypes.byref(out_id))
            log_id = out_id.value
            if text and text.decode(errors="replace") not in message:
                message = f"{message}: {text.decode(errors='replace')}"
        return error_for(code, message, log_id)

    # ---- frames ----------------------------------------------------------------------
    @overload
    def render(
        self,
        camera: Sequence[float] = ...,
        yaw: float = ...,
        pitch: float = ...,
        fov: float = ...,
        sun: Sequence[float] = ...,
        time: float = ...,
        frames: int = ...,
        fps: float = ...,
        velocity: Sequence[float] = ...,
        reset_history: bool = ...,
        return_cloud: Literal[False] = ...,
    ) -> np.ndarray: ...

    @overload
    def render(
        self,
        camera: Sequence[float] = ...,
        yaw: float = ...,
        pitch: float = ...,
        fov: float = ...,
        sun: Sequence[float] = ...,
        time: float = ...,
        frames: int = ...,
        fps: float = ...,
        velocity: Sequence[float] = ...,
        reset_history: bool = ...,
        *,
        return_cloud: Literal[True],
    ) -> Tuple[np.ndarray, np.ndarray]: ...

    def render(
        self,
        camera: Sequence[float] = (0.0, 350.0, 0.0),
        yaw: float = 0.0,
        pitch: float = 8.0,
        fov: float = 60.0,
        sun: Sequence[float] = (35.0, 25.0),
        time: float = 0.0,
        frames: int = 1,
        fps: float = 60.0,
        velocity: Sequence[float] = (0.0, 0.0, 0.0),
        reset_history: bool = False,
        return_cloud: bool = False,
    ) -> Union[np.ndarray, Tuple[np.ndarray, np.ndarray]]:
        """Renders ``frames`` frames and returns the last one.

        Frame k is at simulation time ``time + k / fps`` with the camera at
        ``camera + velocity * k / fps``. The frames continue the view's temporal history
        (pass ``reset_history=True`` after a cut: CSK_FRAME_RESET_HISTORY); the library also
        drops it by itself when the camera moves more than 1 km or time jumps more than 2 s
        between two frames. The first call also generates the noise and weather
        (csk_vk_cmd_prepare), after the weather updates given before it.

        Args:
            camera: world position in metres, Y up (any magnitude).
            yaw: degrees in the horizontal plane from -Z toward +X.
            pitch: degrees, positive upward.
            fov: vertical field of view in degrees, between 0 and 180.
            sun: (azimuth, elevation) in degrees; azimuth like yaw, so equal values face
                the sun.
            time: simulation time of the first frame in seconds; it drives the wind.
            frames: frames to render, 1 or more; only the last is read back.
            fps: frames per second between those frames.
            velocity: camera velocity in m/s during the frames.
            reset_history: drop the temporal history on the first frame.
            return_cloud: also return the cloud layer (see Returns).

        Returns:
            float32 array of shape (height, width, 4), row 0 at the top: R, G, B the final
            linear HDR colour (sky and clouds), A the cloud opacity, 1 - transmittance. With
            ``return_cloud``, ``(image, cloud)`` where ``cloud`` is the cloud's
            in-scattered radiance, premultiplied (RGB), and its opacity (A).

        Raises:
            TypeError, ValueError: a bad argument, named in the message.
            CloudskyError: the library refused the frame (e.g. OutOfRangeError with
                CSK_LOG_ID_FRAME_DEGENERATE) or Vulkan failed (VulkanError).
        """
        cam = _vector("camera", camera, 3)
        vel = _vector("velocity", velocity, 3)
        sun_angles = _vector("sun", sun, 2)
        yaw_v, pitch_v, time_v = _real("yaw", yaw), _real("pitch", pitch), _real("time", time)
        fov_v = _real("fov", fov)
        if not 0.0 < fov_v < 180.0:
            raise ValueError(f"fov: {fov_v} degrees is outside (0, 180)")
        fps_v = _real("fps", fps)
        if fps_v <= 0.0:
            raise ValueError(f"fps: {fps_v} is not positive")
        count = _count("frames", frames, 1, 0xFFFFFFFF)
        if not isinstance(reset_history, (bool, np.bool_)):
            raise TypeError(f"reset_history: True or False, not {type(reset_history).__name__}")
        with self._lock:
            session = self._live("render")
            image = np.empty((self.height, self.width, 4), np.float32)
            cloud = np.empty_like(image) if return_cloud else self._cloud
            error = ctypes.create_string_buffer(_ERROR_BYTES)
            mark = self._log_mark()
            r = N.pyhost_render(
                session,
                (ctypes.c_double * 3)(*cam),
                yaw_v,
                pitch_v,
                fov_v,
                sun_angles[0],
                sun_angles[1],
                time_v,
                fps_v,
                (ctypes.c_double * 3)(*vel),
                count,
                1 if reset_history else 0,
                image.ctypes.data,
                cloud.ctypes.data,
                error,
                _ERROR_BYTES,
            )
            if r != N.CSK_SUCCESS:
                raise self._fail(r, f"Renderer.render: {error.value.decode(errors='replace')}", mark)
            image[..., 3] = cloud[..., 3]  # the scratch cloud image is shared: under the lock
        return (image, cloud) if return_cloud else image

    # ---- weather ---------------------------------------------------------------------
    @property
    def weather_map_size(self) -> int:
        """Texels per side of the weather map (512 unless chosen at creation)."""
        return int(self.weather_state()["map_size"])

    def update_weather(
        self,
        array: np.ndarray,
        region: Optional[Sequence[int]] = None,
        transition_s: float = 0.0,
        *,
        layer: Optional[int] = None,
    ) -> None:
        """Replaces a region of the weather map (csk_update_weather), from the next frame.

        The weather map is a square of texels (:attr:`weather_map_size` per side) that
        covers one world period (``world_period_m``) and repeats: texel (x, y) covers world
        x in [x, x + 1) * period / size and world z likewise in y. Each texel holds R
        coverage 0..1, G reserved (keep 0), B cloud type (0 stratus, 0.5 stratocumulus,
        1 cumulus); A is ignored. The settings' ``coverage`` multiplies R.

        Args:
            array: shape (height, width, 4), C-contiguous; float32 with R, G, B finite and
                in 0..1, or uint8 (each value / 255). Row j is map row y + j (world z grows
                with the row).
            region: (x, y), the texel where the array's first texel lands; None = (0, 0).
                The array must fit in the map from there.
            transition_s: 0 changes the region at once; above 0, the map blends to the
                new weather over this many seconds of frame time (up to 1e6).
            layer: None (default) replaces the region in every weather map (every layer's);
                1..4 in that layer's own map alone (csk_weather_layer), which the renderer
                must have (``layer_weather_maps`` >= layer; layer 1 always has one).

        Updates are staged without waiting and recorded with the next frame. The staging
        ring holds frames_in_flight + 1 frames' worth: an update that finds it full
        raises NotReadyError and changes nothing (render a frame, then try again); one
        update may hold at most staging_bytes_per_frame bytes (4 per texel).

        Raises:
            TypeError: ``array`` is not a numpy array of float32 or uint8.
            ValueError: its shape is not (h, w, 4), it is not C-contiguous, or a float
                texel is NaN or infinite; ``region`` or ``transition_s`` is malformed.
            OutOfRangeError: a float texel outside 0..1, transition_s negative or too long,
                ``layer`` outside 1..4 or without a map of its own.
            SizeMismatchError: the region leaves the map, or the update is larger than
                staging_bytes_per_frame.
            NotReadyError: the staging ring is full.
        """
        if not isinstance(array, np.ndarray):
            raise TypeError(f"array: a numpy.ndarray of shape (h, w, 4), not {type(array).__name__}")
        if array.dtype == np.float32:
            fmt = N.CSK_WEATHER_FORMAT_RGBA32_FLOAT
        elif array.dtype == np.uint8:
            fmt = N.CSK_WEATHER_FORMAT_RGBA8_UNORM
        else:
            raise TypeError(f"array: dtype {array.dtype} is neither float32 (0..1) nor uint8 (0..255)")
        if array.ndim != 3 or array.shape[2] != 4:
            raise ValueError(f"array: shape {array.shape} is not (height, width, 4) (R coverage, G, B type, A)")
        if array.shape[0] < 1 or array.shape[1] < 1:
            raise ValueError(f"array: shape {array.shape} is empty")
        if not array.flags.c_contiguous:
            raise ValueError("array: not C-contiguous; pass numpy.ascontiguousarray(array)")
        if not array.flags.aligned:
            raise ValueError("array: its data is not aligned to its dtype; pass a copy (array.copy())")
        if fmt == N.CSK_WEATHER_FORMAT_RGBA32_FLOAT:
            bad = ~np.isfinite(array[..., :3])
            if bad.any():
                y, x, c = (int(i) for i in np.argwhere(bad)[0])
                raise ValueError(
                    f"array: texel (row {y}, column {x}) channel {'RGB'[c]} is {array[y, x, c]}, not a finite number"
                )
        if region is None:
            x0, y0 = 0, 0
        else:
            try:
                items = list(region)
            except TypeError:
                raise TypeError(f"region: (x, y) texel offsets, not {type(region).__name__}") from None
            if len(items) != 2:
                raise ValueError(f"region: (x, y), two integers, not {len(items)}")
            x0 = _count("region[0]", items[0], 0, 0xFFFFFFFF)
            y0 = _count("region[1]", items[1], 0, 0xFFFFFFFF)
        duration = _real("transition_s", transition_s)
        target = N.csk_weather_layer()
        if layer is not None:
            target.type = N.CSK_STRUCTURE_TYPE_WEATHER_LAYER
            target.layer = _count("layer", layer, 0, 0xFFFFFFFF)  # 1..4 checked by the library
        update = N.csk_weather_update()
        update.type = N.CSK_STRUCTURE_TYPE_WEATHER_UPDATE
        update.next = ctypes.cast(ctypes.pointer(target), ctypes.c_void_p) if layer is not None else None
        update.x, update.y = x0, y0
        update.width, update.height = array.shape[1], array.shape[0]
        update.format = fmt
        update.texels = array.ctypes.data
        update.row_pitch_bytes = 0
        update.data_bytes = array.nbytes
        update.transition_s = duration
        with self._lock:
            self._live("update_weather")
            mark = self._log_mark()
            r = N.csk_update_weather(self._context, ctypes.byref(update))
            if r != N.CSK_SUCCESS:
                raise self._fail(
                    r,
                    f"Renderer.update_weather: array of {array.shape[1]}x{array.shape[0]} texels at region "
                    f"({x0}, {y0}) on the {self._map_size()}² map: csk_update_weather",
                    mark,
                )

    def set_weather_drift(self, wind_fraction: float) -> None:
        """The map moves with the settings' wind at this fraction of its speed, 0..4: 0 keeps
        it still (the default), 1 moves the weather with the wind that scrolls the noise
        (csk_set_weather_drift). Applies from the next frame."""
        v = _real("wind_fraction", wind_fraction)
        with self._lock:
            self._live("set_weather_drift")
            mark = self._log_mark()
            r = N.csk_set_weather_drift(self._context, v)
            if r != N.CSK_SUCCESS:
                raise self._fail(r, f"Renderer.set_weather_drift: wind_fraction {v}", mark)

    def _map_size(self) -> int:
        state = N.csk_weather_state()
        N.csk_get_weather_state(self._context, ctypes.byref(state))
        return int(state.map_size)

    def weather_state(self) -> Dict[str, Union[int, float, bool]]:
        """csk_get_weather_state as a dict: map_size, transition_running, blend (0 start .. 1
        target of the running transition), transition_start_s, transition_end_s, drift,
        staging_bytes, staging_bytes_per_frame, staging_bytes_in_use, updates_staged,
        updates_recorded, host_owned (True once an update replaced the default weather)."""
        with self._lock:
            self._live("weather_state")
            state = N.csk_weather_state()
            mark = self._log_mark()
            r = N.csk_get_weather_state(self._context, ctypes.byref(state))
            if r != N.CSK_SUCCESS:
                raise self._fail(r, "Renderer.weather_state: csk_get_weather_state", mark)
        out: Dict[str, Union[int, float, bool]] = {}
        for name in (f[0] for f in N.csk_weather_state._fields_):
            if name in ("type", "next"):
                continue
            value = getattr(state, name)
            out[name] = bool(value) if name in ("transition_running", "host_owned") else value
        return out

    # ---- settings --------------------------------------------------------------------
    def settings(self) -> Dict[str, Union[int, float]]:
        """The effective settings, every default filled in (csk_get_settings), by name."""
        with self._lock:
            self._live("settings")
            s = N.csk_settings()
            mark = self._log_mark()
            r = N.csk_get_settings(self._context, ctypes.byref(s))
            if r != N.CSK_SUCCESS:
                raise self._fail(r, "Renderer.settings: csk_get_settings", mark)
        return _settings.to_dict(s)

    def set(self, **settings: Any) -> None:
        """Changes settings fields by name from the next frame on (csk_set_settings), e.g.
        ``renderer.set(coverage=0.8, seed=7)``. The other fields keep their values. A new
        ``seed`` regenerates the noise and the default weather. On error nothing changes.

        Raises:
            InvalidArgumentError: no setting of that name.
            TypeError, ValueError: a value that is not a finite number.
            OutOfRangeError: a value outside its range, or fields that disagree.
        """
        with self._lock:
            self._live("set")
            s = N.csk_settings()
            mark = self._log_mark()
            r = N.csk_get_settings(self._context, ctypes.byref(s))
            if r != N.CSK_SUCCESS:
                raise self._fail(r, "Renderer.set: csk_get_settings", mark)
            _settings.apply(s, settings, "Renderer.set")
            mark = self._log_mark()
            r = N.csk_set_settings(self._context, ctypes.byref(s))
            if r != N.CSK_SUCCESS:
                raise self._fail(r, f"Renderer.set({', '.join(settings)})", mark)

    def set_preset(self, preset: str, **settings: Any) -> None:
        """Replaces every setting with ``preset``'s (csk_settings_default), then ``settings``
        by name, from the next frame on. Raises as :meth:`set`, and InvalidArgumentError for
        an unknown preset."""
        s = _settings.build(preset, settings, "Renderer.set_preset")
        with self._lock:
            self._live("set_preset")
            mark = self._log_mark()
            r = N.csk_set_settings(self._context, ctypes.byref(s))
            if r != N.CSK_SUCCESS:
                raise self._fail(r, f"Renderer.set_preset({preset!r})", mark)

    # ---- measurements ----------------------------------------------------------------
    def timings(self) -> Dict[str, float]:
        """GPU milliseconds per pass of the last rendered frame (GPU timestamps,
        csk_view_get_timings), in recording order: "clouds", "temporal", and "noise",
        "weather", "weather_update" on frames that recorded them; "total" is first
        timestamp to last. Empty before the first frame, or where the queue has no
        timestamps."""
        with self._lock:
            session = self._live("timings")
            view = N.pyhost_view(session)
            if not view:
                return {}
            t = N.csk_timings()
            t.type = N.CSK_STRUCTURE_TYPE_TIMINGS
            mark = self._log_mark()
            r = N.csk_view_get_timings(view, ctypes.byref(t))
            if r == N.CSK_NOT_READY:
                return {}
            if r != N.CSK_SUCCESS:
                raise self._fail(r, "Renderer.timings: csk_view_get_timings", mark)
        out = {t.passes[i].name.decode(): t.passes[i].gpu_ms for i in range(t.pass_count)}
        out["total"] = t.total_gpu_ms
        return out

    def memory_usage(self) -> Dict[str, int]:
        """csk_get_memory_usage as a dict: gpu_bytes (all device memory of the context and
        its views), gpu_noise_bytes, gpu_weather_bytes, gpu_view_bytes, host_bytes,
        gpu_allocation_count."""
        with self._lock:
            self._live("memory_usage")
            m = N.csk_memory_usage()
            mark = self._log_mark()
            r = N.csk_get_memory_usage(self._context, ctypes.byref(m))
            if r != N.CSK_SUCCESS:
                raise self._fail(r, "Renderer.memory_usage: csk_get_memory_usage", mark)
        fields = (f[0] for f in N.csk_memory_usage._fields_)
        return {name: int(getattr(m, name)) for name in fields if name not in ("type", "next")}

    @property
    def device_name(self) -> str:
        """The Vulkan device and driver, e.g. "llvmpipe (LLVM 15.0.6, 256 bits) (...)"."""
        session = self._live("device_name")
        return str(N.pyhost_device_name(session).decode(errors="replace"))

    def log_messages(self) -> List[Tuple[str, str]]:
        """The library's warnings and errors so far: (csk_log_id name, message)."""
        with self._lock:
            session = self._live("log_messages")
            out = []
            out_id = ctypes.c_int32(0)
            for i in range(N.pyhost_log_count(session)):
                text = N.pyhost_log_message(session, i, ctypes.byref(out_id))
                out.append((LOG_IDS.get(out_id.value, str(out_id.value)), (text or b"").decode(errors="replace")))
            return out

    def validation_messages(self) -> List[str]:
        """The validation layer's warnings and errors so far (with ``validation=True``)."""
        with self._lock:
            session = self._live("validation_messages")
            return [
                (N.pyhost_validation_message(session, i) or b"").decode(errors="replace")
                for i in range(N.pyhost_validation_count(session))
            ]


def render(
    width: int = 1280,
    height: int = 720,
    preset: str = "high",
    camera: Sequence[float] = (0.0, 350.0, 0.0),
    yaw: float = 0.0,
    pitch: float = 8.0,
    fov: float = 60.0,
    sun: Sequence[float] = (35.0, 25.0),
    time: float = 0.0,
    settings: Optional[Mapping[str, Any]] = None,
    weather: Optional[np.ndarray] = None,
    *,
    frames: int = 1,
    fps: float = 60.0,
    velocity: Sequence[float] = (0.0, 0.0, 0.0),
    validation: bool = False,
) -> np.ndarray:
    """Renders one view on a Renderer of its own and closes it.

    The defaults are cloudsky-sim's: 1280x720, preset high, camera at (0, 350, 0) m, yaw 0,
    pitch 8, fov 60, sun azimuth 35 and elevation 25 degrees, time 0, one frame.
    ``weather``, when given, replaces the weather map from texel (0, 0) first
    (:meth:`Renderer.update_weather`: (h, w, 4) float32 0..1 or uint8). With ``frames`` > 1
    the temporal history builds over the frames and the last is returned.

    Returns:
        float32 array (height, width, 4): linear RGB and cloud opacity (see
        :meth:`Renderer.render`).
    """
    with Renderer(width, height, preset, settings, validation=validation) as renderer:
        if weather is not None:
            renderer.update_weather(weather)
        return renderer.render(
            camera=camera, yaw=yaw, pitch=pitch, fov=fov, sun=sun, time=time, frames=frames, fps=fps, velocity=velocity
        )
