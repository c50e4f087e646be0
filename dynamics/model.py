"""The JSBSim flight model behind the stand: loading a type, mass and CG, ambient, runway, state.

This module reads and commands JSBSim's property tree for a run; `aircraft_files` loads the
type. Everything it returns is SI.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import jsbsim

from dynamics.aircraft_files import (
    PAYLOAD_STATIONS,
    THRUST_DEVIATION,
    aircraft_xml_path,
    new_fdm,
    read_contacts,
    read_pointmass_names,
)
from dynamics.atmosphere import sea_level_pressure_for_field_pa
from dynamics.catalog import AircraftType
from dynamics.units import FT_M, IN_M, KT_MPS, LB_KG, LBF_N, PSF_PA, SLUGFT3_KGM3


class Props:
    """Fast handles on JSBSim properties (node objects instead of string lookups)."""

    def __init__(self, fdm: jsbsim.FGFDMExec) -> None:
        self._pm = fdm.get_property_manager()
        self._fdm = fdm

    def node(self, name: str) -> jsbsim.FGPropertyNode:
        """The node of a property, created if it does not exist."""
        n = self._pm.get_node(name, True)
        if n is None:
            raise KeyError(name)
        return n


@dataclass(slots=True)
class State:
    """The aircraft state the pilot, the predictor and the recorder see, SI."""

    t_s: float
    x_m: float  # along runway from brake-release point
    y_m: float  # right of centreline
    h_cg_m: float  # CG height above its height at rest (set by the stand)
    h_low_m: float  # lowest contact point above the runway
    tas_mps: float
    cas_mps: float
    gs_mps: float  # ground speed along the runway
    vy_mps: float  # lateral ground speed (right)
    climb_mps: float
    theta_rad: float
    phi_rad: float
    psi_err_rad: float  # heading minus runway heading
    q_rps: float
    p_rps: float
    r_rps: float
    alpha_rad: float
    beta_rad: float
    nx: float  # specific force along the air velocity over g (the method's n_x)
    f_body_g: tuple[
        float, float, float
    ]  # specific force at the CG, body axes (fwd, right, down), g
    nx_pilot: float  # JSBSim's body-axis n-pilot-x-norm, for comparison
    nz: float
    wow_main: bool
    wow_nose: bool
    wow_tail: bool
    thrust_n: tuple[float, ...]
    n2_pct: tuple[float, ...]
    mass_kg: float
    p_pa: float
    t_k: float
    rho_kgm3: float
    gear_pos: float
    drag_n: float  # aerodynamic drag (wind axes)
    lift_n: float  # aerodynamic lift (wind axes)
    ok: bool


class CgUnreachableError(ValueError):
    """The payload stations cannot put the CG there with this fuel load."""

    def __init__(self, range_mac: tuple[float, float]) -> None:
        super().__init__(f"CG reachable from {range_mac[0]:.3f} to {range_mac[1]:.3f} MAC")
        self.range_mac = range_mac  # (forward, aft) reachable, MAC fractions


class FlightModel:
    """One JSBSim aircraft on a runway, with SI accessors and command setters."""

    def __init__(self, at: AircraftType, dt_s: float) -> None:
        self.type = at
        self.dt_s = dt_s
        self.fdm = new_fdm(at, dt_s)
        self.contacts = read_contacts(aircraft_xml_path(at))
        pm_names = read_pointmass_names(aircraft_xml_path(at))
        missing = [n for n in PAYLOAD_STATIONS if n not in pm_names]
        if missing:
            raise ValueError(f"{at.name}: the aircraft file has no point mass {missing[0]!r}")
        self.n_pointmasses = len(pm_names)
        # the file's own point masses (crew, cabins, cargo) are emptied: the load sheet puts
        # the whole payload on the stand's two stations
        self.i_payload = tuple(pm_names.index(n) for n in PAYLOAD_STATIONS)
        self._contact_body: list[tuple[float, float, float]] = []
        self._p = Props(self.fdm)
        p = self._p.node
        ne = at.engines
        self.n_engines = ne
        # a file that takes a command through a property of its own instead of JSBSim's
        # (a FlightGear-style control its FCS reads, e.g. /controls/flight/flaps-cond):
        # [stand.inputs] maps the stand's property to the file's ("{i}": engine index), and
        # [stand.properties] sets constant inputs (a rating selector) before anything runs
        self._inputs = dict(at.inputs)
        for name, value in at.properties.items():
            p(name).set_double_value(value)
        self._in = {
            k: p(k)
            for k in (
                "simulation/sim-time-sec",
                "position/from-start-neu-n-ft",
                "position/from-start-neu-e-ft",
                "position/h-agl-ft",
                "velocities/vt-fps",
                "velocities/vc-kts",
                "velocities/v-north-fps",
                "velocities/v-east-fps",
                "velocities/v-down-fps",
                "attitude/theta-rad",
                "attitude/phi-rad",
                "attitude/psi-rad",
                "velocities/p-rad_sec",
                "velocities/q-rad_sec",
                "velocities/r-rad_sec",
                "aero/alpha-rad",
                "aero/beta-rad",
                "forces/fbx-total-lbs",
                "forces/fby-total-lbs",
                "forces/fbz-total-lbs",
                "velocities/u-aero-fps",
                "velocities/v-aero-fps",
                "velocities/w-aero-fps",
                "accelerations/n-pilot-x-norm",
                "accelerations/Nz",
                "inertia/weight-lbs",
                "atmosphere/P-psf",
                "atmosphere/T-R",
                "atmosphere/rho-slugs_ft3",
                "gear/gear-pos-norm",
                "forces/fwx-aero-lbs",
                "forces/fwz-aero-lbs",
            )
        }
        self._getters = tuple(node.get_double_value for node in self._in.values())
        self.cas_kts_getter = self._in["velocities/vc-kts"].get_double_value
        self._thrust = [p(f"propulsion/engine[{i}]/thrust-lbs") for i in range(ne)]
        self._thrust_k_n = LBF_N
        self._gust_n = p("atmosphere/gust-north-fps")
        self._gust_e = p("atmosphere/gust-east-fps")
        # a turbofan's core speed is N2; a turboprop (FGTurboProp) has only its gas
        # generator's N1: the spool-up and run-down checks read that one instead
        self._n2 = [
            p(f"propulsion/engine[{i}]/n2")
            if self._pm_has(f"propulsion/engine[{i}]/n2")
            or not self._pm_has(f"propulsion/engine[{i}]/n1")
            else p(f"propulsion/engine[{i}]/n1")
            for i in range(ne)
        ]
        self._thrust_get = tuple(node.get_double_value for node in self._thrust)
        self._n2_get = tuple(node.get_double_value for node in self._n2)
        # JSBSim files wheels under gear/unit[i] and structure points under contact/unit[i]
        self._wow = [
            p(f"{'contact' if c.kind == 'STRUCTURE' else 'gear'}/unit[{i}]/WOW")
            for i, c in enumerate(self.contacts)
        ]
        self._wow_get = tuple(node.get_double_value for node in self._wow)
        self.i_main = [i for i, c in enumerate(self.contacts) if c.brake_group in ("LEFT", "RIGHT")]
        z_main = min((self.contacts[i].z_m for i in self.i_main), default=0.0)
        x_main = min((self.contacts[i].x_m for i in self.i_main), default=0.0)
        # the nose gear: an unbraked wheel forward of the mains at about their height
        # (tail bumpers and engine-pod contacts sit higher)
        self.i_nose = [
            i
            for i, c in enumerate(self.contacts)
            if c.kind == "BOGEY"
            and c.brake_group == "NONE"
            and c.x_m < x_main - 2.0
            and abs(c.z_m - z_main) < 0.5
            and "TAIL" not in c.name.upper()
        ]
        self.i_tail = [i for i, c in enumerate(self.contacts) if "TAIL" in c.name.upper()]
        self._out_throttle = [
            p(self.input_property("fcs/throttle-cmd-norm[{i}]", i)) for i in range(ne)
        ]
        self._out = {
            k: p(self.input_property(k))
            for k in (
                "fcs/elevator-cmd-norm",
                "fcs/pitch-trim-cmd-norm",
                "fcs/aileron-cmd-norm",
                "fcs/rudder-cmd-norm",
                "fcs/steer-cmd-norm",
                "fcs/left-brake-cmd-norm",
                "fcs/right-brake-cmd-norm",
                "fcs/center-brake-cmd-norm",
                "fcs/spoiler-cmd-norm",
                "fcs/speedbrake-cmd-norm",
                "fcs/flap-cmd-norm",
                "gear/gear-cmd-norm",
            )
        }
        self.heading_rad = 0.0
        self._cos_hdg, self._sin_hdg = 1.0, 0.0
        self.h_cg_rest_m = 0.0
        self.x0_m = 0.0
        self.y0_m = 0.0

    # --- set-up -----------------------------------------------------------------------------
    def input_property(self, name: str, engine: int | None = None) -> str:
        """The property that takes the stand's command `name` in this file ([stand.inputs];
        JSBSim's own by default). `name` may hold "{i}", filled with the engine index."""
        mapped = self._inputs.get(name, name)
        return mapped.format(i=engine) if engine is not None else mapped

    def set_mass_cg(self, gross_kg: float, cg_mac: float, fuel_kg: float | None = None) -> None:
        """Load fuel and the two payload stations so that gross mass and CG come out as asked.

        Light, the type's default fuel leaves too little payload to move the CG: the load
        sheet then trades fuel for payload (down to 500 kg of fuel) before giving up.
        """
        at = self.type
        fuel0 = at.fuel_kg if fuel_kg is None else fuel_kg
        tries = [fuel0] if fuel_kg is not None else [fuel0, 0.5 * fuel0, 1000.0, 500.0]
        err: ValueError | None = None
        reach: list[tuple[float, float]] = []  # the CG range of each fuel load tried, MAC
        for fuel in tries:
            try:
                self._load(gross_kg, cg_mac, fuel)
                return
            except CgUnreachableError as exc:
                reach.append(exc.range_mac)
            except ValueError as exc:
                err = err or exc
        if reach:  # the widest the load sheet reaches at this mass, any fuel load it tried
            lo, hi = min(r[0] for r in reach), max(r[1] for r in reach)
            raise ValueError(
                f"mass.cg_mac {cg_mac:.3f} not reachable at {gross_kg:.0f} kg with this "
                f"loading; allowed: {lo:.3f} to {hi:.3f}"
            )
        assert err is not None
        raise err

    def _load(self, gross_kg: float, cg_mac: float, fuel: float) -> None:
        at = self.type
        fdm = self.fdm
        n_tanks = 0
        while self._pm_has(f"propulsion/tank[{n_tanks}]/contents-lbs"):
            n_tanks += 1
        for i in range(self.n_pointmasses):
            fdm[f"inertia/pointmass-weight-lbs[{i}]"] = 0.0
        # fuel in equal shares over the tanks
        empty_w_kg = fdm["inertia/empty-weight-lbs"] * LB_KG
        fuel = max(0.0, min(fuel, gross_kg - empty_w_kg - 500.0))
        share = fuel / max(n_tanks, 1)
        for i in range(n_tanks):
            fdm[f"propulsion/tank[{i}]/contents-lbs"] = share / LB_KG
        fdm.run_ic()
        w0_kg = fdm["inertia/weight-lbs"] * LB_KG
        x0_m = fdm["inertia/cg-x-in"] * IN_M
        wp = gross_kg - w0_kg
        if wp < 0.0:
            raise ValueError(
                f"mass.gross_kg {gross_kg:.0f} below empty + minimum fuel {w0_kg:.0f} kg"
            )
        i_f, i_a = self.i_payload
        xf = fdm[f"inertia/pointmass-location-X-inches[{i_f}]"] * IN_M
        xa = fdm[f"inertia/pointmass-location-X-inches[{i_a}]"] * IN_M
        x_target = at.cg_x_m(cg_mac)
        # w_f + w_a = wp ; w_f xf + w_a xa = gross x_t - w0 x0
        moment = gross_kg * x_target - w0_kg * x0_m
        w_a = (moment - wp * xf) / (xa - xf) if wp > 0 else 0.0
        w_f = wp - w_a
        if wp > 0 and (w_a < -1e-6 or w_f < -1e-6):
            lo = (w0_kg * x0_m + wp * xf) / gross_kg
            hi = (w0_kg * x0_m + wp * xa) / gross_kg
            raise CgUnreachableError(
                ((lo - at.lemac_x_m) / at.mac_m, (hi - at.lemac_x_m) / at.mac_m)
            )
        fdm[f"inertia/pointmass-weight-lbs[{i_f}]"] = max(w_f, 0.0) / LB_KG
        fdm[f"inertia/pointmass-weight-lbs[{i_a}]"] = max(w_a, 0.0) / LB_KG

    def set_existing(self, name: str, value: float) -> None:
        """Set a JSBSim property that must already exist (a typo must not create a dead node)."""
        if not self._pm_has(name):
            raise KeyError(f"JSBSim property {name!r} does not exist for {self.type.name}")
        self.fdm[name] = value

    def _pm_has(self, name: str) -> bool:
        return self.fdm.get_property_manager().hasNode(name)

    def cg_mac(self) -> float:
        """The model's current CG, fraction of MAC."""
        return (self.fdm["inertia/cg-x-in"] * IN_M - self.type.lemac_x_m) / self.type.mac_m

    def set_ambient(
        self,
        isa_dev_c: float,
        field_pressure_pa: float,
        elevation_m: float,
        wind_north_mps: float,
        wind_east_mps: float,
    ) -> None:
        """Temperature deviation, the field's static pressure (Pa, at elevation_m) and a
        constant wind: JSBSim's sea-level pressure is set so its warm or cold column gives the
        field that pressure."""
        p_sl_pa = sea_level_pressure_for_field_pa(field_pressure_pa, elevation_m, isa_dev_c)
        self.set_existing("atmosphere/delta-T", isa_dev_c * 1.8)
        self.set_existing("atmosphere/P-sl-psf", p_sl_pa / PSF_PA)
        self.set_existing("atmosphere/wind-north-fps", wind_north_mps / FT_M)
        self.set_existing("atmosphere/wind-east-fps", wind_east_mps / FT_M)

    def set_thrust_factor(self, factor: float) -> None:
        """Delivered thrust of every engine over the model's rated thrust (1: as rated)."""
        self.set_existing(THRUST_DEVIATION, factor - 1.0)
        self._thrust_k_n = LBF_N * factor  # the state reports the thrust delivered, N

    def set_gust(self, north_mps: float, east_mps: float) -> None:
        """The gust added to the mean wind, m/s (north, east)."""
        self._gust_n.set_double_value(north_mps / FT_M)
        self._gust_e.set_double_value(east_mps / FT_M)

    def set_turbulence(self, level: str, wind_at_20ft_mps: float, seed: int) -> None:
        """MIL-F-8785C turbulence of a severity (none/light/moderate/severe), seeded."""
        self.set_existing("atmosphere/randomseed", float(seed))
        if level == "none":
            self.set_existing("atmosphere/turb-type", 0)
            return
        self.set_existing("atmosphere/turb-type", 3)  # ttMilspec
        w20 = max(wind_at_20ft_mps, 2.0) / FT_M
        self.set_existing("atmosphere/turbulence/milspec/windspeed_at_20ft_AGL-fps", w20)
        sev = {"light": 3, "moderate": 4, "severe": 6}[level]
        self.set_existing("atmosphere/turbulence/milspec/severity", sev)

    def set_surface(self, rolling_mu: float, braking_mu: float) -> None:
        """Rolling and maximum braking friction coefficients of the wheels on this surface."""
        for i, c in enumerate(self.contacts):
            if c.kind != "BOGEY":
                continue
            self.fdm[f"gear/unit[{i}]/rolling_friction_coeff"] = rolling_mu
            if c.brake_group in ("LEFT", "RIGHT"):  # braked wheels: the anti-skid limit
                self.fdm[f"gear/unit[{i}]/static_friction_coeff"] = braking_mu
                self.fdm[f"gear/unit[{i}]/dynamic_friction_coeff"] = 0.8 * braking_mu

    def place_on_runway(
        self,
        elevation_m: float,
        heading_deg: float,
        flaps_cmd_norm: float,
        wind_north_mps: float = 0.0,
        wind_east_mps: float = 0.0,
    ) -> None:
        """Initial conditions: at rest on the runway threshold in a steady wind, engines at idle."""
        fdm = self.fdm
        self.heading_rad = math.radians(heading_deg)
        self._cos_hdg, self._sin_hdg = math.cos(self.heading_rad), math.sin(self.heading_rad)
        contacts_z = [c.z_m for c in self.contacts if c.kind == "BOGEY"]
        cg_z = fdm["inertia/cg-z-in"] * IN_M
        h0 = cg_z - min(contacts_z) if contacts_z else 3.0
        fdm["ic/lat-geod-deg"] = 0.0
        fdm["ic/long-gc-deg"] = 0.0
        fdm["ic/terrain-elevation-ft"] = elevation_m / FT_M
        fdm["ic/h-agl-ft"] = (h0 + 0.05) / FT_M
        fdm["ic/psi-true-deg"] = heading_deg
        fdm["ic/theta-deg"] = 0.0
        fdm["ic/phi-deg"] = 0.0
        fdm["ic/u-fps"] = 0.0
        fdm["ic/v-fps"] = 0.0
        fdm["ic/w-fps"] = 0.0
        fdm["ic/p-rad_sec"] = 0.0
        fdm["ic/q-rad_sec"] = 0.0
        fdm["ic/r-rad_sec"] = 0.0
        speed = math.hypot(wind_north_mps, wind_east_mps)
        fdm["ic/vw-mag-fps"] = speed / FT_M
        # JSBSim's IC wind direction is the direction the air moves towards (measured)
        fdm["ic/vw-dir-deg"] = (
            math.degrees(math.atan2(wind_east_mps, wind_north_mps)) % 360.0 if speed else 0.0
        )
        fdm[self.input_property("fcs/flap-cmd-norm")] = flaps_cmd_norm
        fdm[self.input_property("gear/gear-cmd-norm")] = 1.0
        fdm["gear/gear-pos-norm"] = 1.0
        if not fdm.run_ic():
            raise RuntimeError("JSBSim rejected the initial conditions")
        fdm["propulsion/set-running"] = -1
        self._update_contact_offsets()
        for i in range(self.n_engines):
            self._out_throttle[i].set_double_value(0.0)

    def mark_datum(self) -> None:
        """Take the present position as the brake-release point and the CG height as h = 0."""
        n = self._in
        self.x0_m, self.y0_m = self._xy_raw()
        self.h_cg_rest_m = n["position/h-agl-ft"].get_double_value() * FT_M
        self._update_contact_offsets()

    def _update_contact_offsets(self) -> None:
        """Body-axis offsets of the contact points from the CG (x fwd, y right, z down), m."""
        f = self.fdm
        xc, yc, zc = (f[f"inertia/cg-{a}-in"] * IN_M for a in "xyz")
        self._contact_body = [(-(c.x_m - xc), c.y_m - yc, -(c.z_m - zc)) for c in self.contacts]

    def _xy_raw(self) -> tuple[float, float]:
        n = self._in
        north = n["position/from-start-neu-n-ft"].get_double_value() * FT_M
        east = n["position/from-start-neu-e-ft"].get_double_value() * FT_M
        c, s = math.cos(self.heading_rad), math.sin(self.heading_rad)
        return north * c + east * s, -north * s + east * c

    # --- running ----------------------------------------------------------------------------
    def step(self) -> bool:
        """Advance the flight model one step; False if JSBSim stopped."""
        return bool(self.fdm.run())

    def set_engine_running(self, engine_index: int, running: bool) -> None:
        """Cut (flame out) or relight one engine (0-based JSBSim index)."""
        self.fdm["propulsion/active_engine"] = engine_index
        self.fdm["propulsion/cutoff_cmd"] = 0 if running else 1

    def command(
        self,
        throttle: tuple[float, ...],
        elevator: float,
        aileron: float,
        rudder: float,
        steer: float,
        brake: float,
        spoiler: float,
        gear_down: bool,
        pitch_trim: float,
    ) -> None:
        """Send the pilot's commands (normalised, JSBSim sign conventions)."""
        for node, v in zip(self._out_throttle, throttle, strict=False):
            node.set_double_value(v)
        o = self._out
        o["fcs/elevator-cmd-norm"].set_double_value(elevator)
        o["fcs/pitch-trim-cmd-norm"].set_double_value(pitch_trim)
        o["fcs/aileron-cmd-norm"].set_double_value(aileron)
        o["fcs/rudder-cmd-norm"].set_double_value(rudder)
        o["fcs/steer-cmd-norm"].set_double_value(steer)
        o["fcs/left-brake-cmd-norm"].set_double_value(brake)
        o["fcs/right-brake-cmd-norm"].set_double_value(brake)
        o["fcs/center-brake-cmd-norm"].set_double_value(brake)
        o["fcs/spoiler-cmd-norm"].set_double_value(spoiler)
        o["fcs/speedbrake-cmd-norm"].set_double_value(spoiler)
        o["gear/gear-cmd-norm"].set_double_value(1.0 if gear_down else 0.0)

    def state(self) -> State:
        """Read the present state (SI)."""
        (
            t_s,
            north_ft,
            east_ft,
            h_agl_ft,
            vt_fps,
            vc_kts,
            vn_fps,
            ve_fps,
            vd_fps,
            th,
            ph,
            psi,
            p_rps,
            q_rps,
            r_rps,
            alpha,
            beta,
            fxt,
            fyt,
            fzt,
            u,
            v,
            w,
            nx_pilot,
            nz,
            w_lbs,
            p_psf,
            t_r,
            rho_sl,
            gear_pos,
            drag_lbs,
            lift_lbs,
        ) = [g() for g in self._getters]
        c, s = self._cos_hdg, self._sin_hdg
        north, east = north_ft * FT_M, east_ft * FT_M
        x_raw, y_raw = north * c + east * s, -north * s + east * c
        vn, ve = vn_fps * FT_M, ve_fps * FT_M
        # specific force at the CG along the air velocity. JSBSim's forces/fb?-total-lbs are
        # the sum of aerodynamic, propulsive, ground and external forces: gravity is not in
        # them (checked: in a climb at gamma = 0.2 rad, subtracting the weight components
        # made n_x exceed (dV/dt)/g + sin(gamma) by sin(gamma)).
        fx, fy, fz = fxt, fyt, fzt
        vt = math.sqrt(u * u + v * v + w * w)
        nx = (fx * u + fy * v + fz * w) / (vt * w_lbs) if vt > 0.5 else fx / w_lbs
        psi_err = (psi - self.heading_rad + math.pi) % (2 * math.pi) - math.pi
        sth, cth, sph, cph = math.sin(th), math.cos(th), math.sin(ph), math.cos(ph)
        h_agl_cg = h_agl_ft * FT_M
        # height of each contact point: CG height minus the down component of its offset
        low = min(
            h_agl_cg - (-sth * xb + sph * cth * yb + cph * cth * zb)
            for xb, yb, zb in self._contact_body
        )
        wg = self._wow_get
        h_cg = h_agl_cg
        tas = vt_fps * FT_M
        ok = math.isfinite(h_cg) and math.isfinite(tas) and math.isfinite(x_raw)
        return State(
            t_s=t_s,
            x_m=x_raw - self.x0_m,
            y_m=y_raw - self.y0_m,
            h_cg_m=h_cg - self.h_cg_rest_m,
            h_low_m=max(0.0, low),
            tas_mps=tas,
            # the pitot reads the airspeed along the body axis: a crosswind's side component
            # is not airspeed to the wing (JSBSim's vc is the whole air-velocity vector)
            cas_mps=vc_kts * KT_MPS * (u / vt if vt > 1.0 else 1.0),
            gs_mps=vn * c + ve * s,
            vy_mps=-vn * s + ve * c,
            climb_mps=-vd_fps * FT_M,
            theta_rad=th,
            phi_rad=ph,
            psi_err_rad=psi_err,
            q_rps=q_rps,
            p_rps=p_rps,
            r_rps=r_rps,
            alpha_rad=alpha,
            beta_rad=beta,
            nx=nx,
            f_body_g=(fx / w_lbs, fy / w_lbs, fz / w_lbs),
            nx_pilot=nx_pilot,
            nz=nz,
            wow_main=any(wg[i]() > 0.5 for i in self.i_main),
            wow_nose=any(wg[i]() > 0.5 for i in self.i_nose),
            wow_tail=any(wg[i]() > 0.5 for i in self.i_tail),
            thrust_n=tuple([t() * self._thrust_k_n for t in self._thrust_get]),
            n2_pct=tuple([t() for t in self._n2_get]),
            mass_kg=w_lbs * LB_KG,
            p_pa=p_psf * PSF_PA,
            t_k=t_r / 1.8,
            rho_kgm3=rho_sl * SLUGFT3_KGM3,
            gear_pos=gear_pos,
            drag_n=drag_lbs * LBF_N,
            lift_n=lift_lbs * LBF_N,
            ok=ok,
        )
