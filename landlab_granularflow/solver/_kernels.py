"""Numba kernels of the finite-volume scheme.

Every array here is a flat view of a raster in Landlab's node order
(``node = row * n_cols + col``). A *face* is identified by the node on its
low side: x-face ``i`` lies between nodes ``i`` and ``i + 1``, y-face ``i``
between nodes ``i`` and ``i + n_cols``; face arrays have one entry per node
and the entries of the last column (x) or last row (y) are unused.

Each kernel loops over rows in parallel (``numba.prange``) and allocates
nothing, so the time loop is free of temporaries. The arithmetic of one face
and of one node lives in small inlined functions, shared by both axes, so
that each numerical step has exactly one implementation.
"""

import math

import numba as nb
import numpy as np

#: Node kinds: evolved cells, open (outflow) boundary nodes, walls.
ACTIVE, OPEN, WALL = 0, 1, 2

#: Rows of the terrain table (see :class:`landlab_granularflow.terrain.Terrain`).
(
    GRAVITY_X, GRAVITY_Y,
    INVERSE_METRIC_XX, INVERSE_METRIC_XY, INVERSE_METRIC_YY,
    METRIC_X, METRIC_Y,
    HESSIAN_XX, HESSIAN_XY, HESSIAN_YY,
    NORMAL_GRAVITY, COSINE, SLOPE_X, SLOPE_Y,
) = range(14)  # fmt: skip
N_TERRAIN_ROWS = 14

_JIT = {"cache": True, "nogil": True}
_PAR = {"cache": True, "nogil": True, "parallel": True}


@nb.njit(inline="always", **_JIT)
def _minmod(a, b):
    if a * b <= 0.0:
        return 0.0
    return a if abs(a) < abs(b) else b


@nb.njit(inline="always", **_JIT)
def _limited_difference(values, node, stride, kind):
    """Minmod-limited difference of ``values`` across ``node`` along ``stride``.

    First order (zero) next to a node that is not evolved, so that walls and
    open boundaries never feed their ghost values into the reconstruction.
    """
    if kind[node - stride] != ACTIVE or kind[node + stride] != ACTIVE:
        return 0.0
    return _minmod(
        values[node] - values[node - stride], values[node + stride] - values[node]
    )


@nb.njit(inline="always", **_JIT)
def _limited_surface_difference(thickness, bed, node, stride, kind):
    """Minmod-limited difference of the free surface ``thickness + bed``."""
    if kind[node - stride] != ACTIVE or kind[node + stride] != ACTIVE:
        return 0.0
    here = thickness[node] + bed[node]
    return _minmod(
        here - thickness[node - stride] - bed[node - stride],
        thickness[node + stride] + bed[node + stride] - here,
    )


@nb.njit(inline="always", **_JIT)
def _reconstruct(node, stride, side, thickness, normal, tangent, bed, kind, wb):
    """MUSCL face values (thickness, normal and tangential velocity, bed).

    ``side`` is +0.5 for the face above ``node`` and -0.5 for the face below.
    With ``wb`` (hydrostatic reconstruction) the free surface is limited
    instead of the bed, so that a lake at rest reconstructs to a flat surface.
    """
    d_thick = _limited_difference(thickness, node, stride, kind)
    h = thickness[node] + side * d_thick
    un = normal[node] + side * _limited_difference(normal, node, stride, kind)
    ut = tangent[node] + side * _limited_difference(tangent, node, stride, kind)
    b = bed[node]
    if wb:
        d_surface = _limited_surface_difference(thickness, bed, node, stride, kind)
        b += side * (d_surface - d_thick)
    return h, un, ut, b


@nb.njit(inline="always", **_JIT)
def _face_flux(
    low,
    stride,
    thickness,
    normal,
    tangent,
    bed,
    k_coef,
    kind,
    face_gravity,
    face_nu,
    wb,
    conservative,
):
    """Rusanov flux across the face between ``low`` and ``low + stride``.

    Returns ``(mass, normal momentum, tangential momentum, pressure seen by
    the low node, pressure seen by the high node, wave speed)``. The pressure
    is ``1/2 g_f H^2`` (times the face K in the conservative form); with
    hydrostatic reconstruction each side sees its own unclipped pressure
    (Audusse et al. 2004). A wall is a mirror ghost, an open boundary a ghost
    that copies the inner state and lets the normal velocity point outwards
    only.
    """
    high = low + stride
    k_low = kind[low]
    k_high = kind[high]
    if k_low != ACTIVE and k_high != ACTIVE:
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    if k_low == ACTIVE:
        h_l, u_l, t_l, b_l = _reconstruct(
            low, stride, 0.5, thickness, normal, tangent, bed, kind, wb
        )
        kc_l = k_coef[low]
    if k_high == ACTIVE:
        h_r, u_r, t_r, b_r = _reconstruct(
            high, stride, -0.5, thickness, normal, tangent, bed, kind, wb
        )
        kc_r = k_coef[high]
    if k_low != ACTIVE:
        h_l, t_l, b_l, kc_l = h_r, t_r, b_r, kc_r
        u_l = -u_r if k_low == WALL else min(u_r, 0.0)
    elif k_high != ACTIVE:
        h_r, t_r, b_r, kc_r = h_l, t_l, b_l, kc_l
        u_r = -u_l if k_high == WALL else max(u_l, 0.0)

    if wb:
        b_star = max(b_l, b_r)
        hs_l = max(0.0, h_l + b_l - b_star)
        hs_r = max(0.0, h_r + b_r - b_star)
    else:
        hs_l = h_l
        hs_r = h_r

    g_f = face_gravity[low]
    k_max = max(kc_l, kc_r)
    speed = max(abs(u_l), abs(u_r)) + math.sqrt(
        k_max * g_f * max(hs_l, hs_r) * face_nu[low]
    )
    mass = 0.5 * (hs_l * u_l + hs_r * u_r) - 0.5 * speed * (hs_r - hs_l)
    mom_n = 0.5 * (hs_l * u_l * u_l + hs_r * u_r * u_r) - 0.5 * speed * (
        hs_r * u_r - hs_l * u_l
    )
    mom_t = 0.5 * (hs_l * u_l * t_l + hs_r * u_r * t_r) - 0.5 * speed * (
        hs_r * t_r - hs_l * t_l
    )
    p_centre = 0.25 * g_f * (hs_l * hs_l + hs_r * hs_r)
    p_low = p_centre + 0.5 * g_f * (h_l * h_l - hs_l * hs_l)
    p_high = p_centre + 0.5 * g_f * (h_r * h_r - hs_r * hs_r)
    if conservative:
        k_mean = 0.5 * (kc_l + kc_r)
        p_low *= k_mean
        p_high *= k_mean
    return mass, mom_n, mom_t, p_low, p_high, speed


@nb.njit(**_PAR)
def face_fluxes(
    n_cols,
    thickness,
    u,
    v,
    bed,
    kx,
    ky,
    kind,
    face_gravity_x,
    face_gravity_y,
    face_nu_x,
    face_nu_y,
    wb,
    conservative,
    flux_x,
    flux_y,
    row_speed,
):
    """Fluxes on every x- and y-face.

    ``flux_x`` and ``flux_y`` have shape ``(5, n_nodes)``: mass, normal and
    tangential momentum, and the pressures seen by the low and high node.
    ``row_speed[row, 0]`` and ``row_speed[row, 1]`` receive the largest x and
    y wave speeds of the faces in that row (for the CFL condition).
    """
    n_rows = thickness.size // n_cols
    for row in nb.prange(n_rows):
        sx = 0.0
        sy = 0.0
        for col in range(n_cols):
            low = row * n_cols + col
            if col < n_cols - 1:
                m, fn, ft, pl, ph, a = _face_flux(
                    low, 1, thickness, u, v, bed, kx, kind,
                    face_gravity_x, face_nu_x, wb, conservative,
                )  # fmt: skip
                flux_x[0, low] = m
                flux_x[1, low] = fn
                flux_x[2, low] = ft
                flux_x[3, low] = pl
                flux_x[4, low] = ph
                sx = max(sx, a)
            if row < n_rows - 1:
                m, fn, ft, pl, ph, a = _face_flux(
                    low, n_cols, thickness, v, u, bed, ky, kind,
                    face_gravity_y, face_nu_y, wb, conservative,
                )  # fmt: skip
                flux_y[0, low] = m
                flux_y[1, low] = fn
                flux_y[2, low] = ft
                flux_y[3, low] = pl
                flux_y[4, low] = ph
                sy = max(sy, a)
        row_speed[row, 0] = sx
        row_speed[row, 1] = sy


@nb.njit(inline="always", **_JIT)
def _face_weight(node, other, static, thickness, film, kind, lock):
    """0 if the face between two resting or dry cells is locked, else 1.

    The static-face lock (George & Iverson 2014, D-Claw's interface yield
    test) stops the Rusanov diffusion from slumping a pile that friction
    holds at rest.
    """
    if not lock or kind[other] != ACTIVE:
        return 1.0
    s_a = static[node]
    s_b = static[other]
    if not (s_a or s_b):
        return 1.0
    if (s_a or thickness[node] <= film) and (s_b or thickness[other] <= film):
        return 0.0
    return 1.0


@nb.njit(**_PAR)
def node_update(
    n_cols,
    dx,
    dy,
    dt,
    thickness,
    qx,
    qy,
    u,
    v,
    kx,
    ky,
    kind,
    terrain,
    flux_x,
    flux_y,
    bed,
    static,
    lock,
    film,
    centripetal,
    seed_form,
    wb,
    thickness_new,
    qx_new,
    qy_new,
    speed_new,
    normal_load,
):
    """Predict the state after ``dt`` without basal friction (form B update).

    ``terrain`` has shape ``(N_TERRAIN_ROWS, n_nodes)``, rows as named by the
    module constants (see :class:`landlab_granularflow.terrain.Terrain`).

    Writes the predicted thickness and momentum, the predicted 3-D speed
    ``|U| = sqrt(u.G u)`` and the basal normal load per unit thickness
    ``c (g + f_c kappa)_+``. Returns the volume flux (m^3/s) through open
    boundary faces.
    """
    n_rows = thickness.size // n_cols
    outflow = 0.0
    for row in nb.prange(n_rows):
        for col in range(n_cols):
            i = row * n_cols + col
            if kind[i] != ACTIVE:
                continue
            west = i - 1
            south = i - n_cols
            w_e = _face_weight(i, i + 1, static, thickness, film, kind, lock)
            w_w = _face_weight(i, west, static, thickness, film, kind, lock)
            w_n = _face_weight(i, i + n_cols, static, thickness, film, kind, lock)
            w_s = _face_weight(i, south, static, thickness, film, kind, lock)

            mass_e = w_e * flux_x[0, i]
            mass_w = w_w * flux_x[0, west]
            mass_n = w_n * flux_y[0, i]
            mass_s = w_s * flux_y[0, south]
            d_h = -(mass_e - mass_w) / dx - (mass_n - mass_s) / dy
            leaving = 0.0
            if kind[i + 1] == OPEN:
                leaving += mass_e * dy
            if kind[west] == OPEN:
                leaving -= mass_w * dy
            if kind[i + n_cols] == OPEN:
                leaving += mass_n * dx
            if kind[south] == OPEN:
                leaving -= mass_s * dx
            outflow += leaving

            adv_x = -(w_e * flux_x[1, i] - w_w * flux_x[1, west]) / dx - (
                w_n * flux_y[2, i] - w_s * flux_y[2, south]
            ) / dy
            adv_y = -(w_e * flux_x[2, i] - w_w * flux_x[2, west]) / dx - (
                w_n * flux_y[1, i] - w_s * flux_y[1, south]
            ) / dy

            h = thickness[i]
            force_x = -(flux_x[3, i] - flux_x[4, west]) / dx
            force_y = -(flux_y[3, i] - flux_y[4, south]) / dy
            if seed_form:
                force_x *= kx[i]
                force_y *= ky[i]
            if wb:
                # Centred in-cell bed term of the second-order hydrostatic
                # reconstruction: -g_n H db, with db the reconstructed bed step.
                bed_x = _limited_surface_difference(
                    thickness, bed, i, 1, kind
                ) - _limited_difference(thickness, i, 1, kind)
                bed_y = _limited_surface_difference(
                    thickness, bed, i, n_cols, kind
                ) - _limited_difference(thickness, i, n_cols, kind)
                force_x -= terrain[NORMAL_GRAVITY, i] * h * bed_x / dx
                force_y -= terrain[NORMAL_GRAVITY, i] * h * bed_y / dy
            force_x += h * terrain[GRAVITY_X, i]
            force_y += h * terrain[GRAVITY_Y, i]

            ui = u[i]
            vi = v[i]
            kappa = (
                ui * ui * terrain[HESSIAN_XX, i]
                + 2.0 * ui * vi * terrain[HESSIAN_XY, i]
                + vi * vi * terrain[HESSIAN_YY, i]
            )
            acc_x = (
                terrain[INVERSE_METRIC_XX, i] * force_x
                + terrain[INVERSE_METRIC_XY, i] * force_y
            )
            acc_y = (
                terrain[INVERSE_METRIC_XY, i] * force_x
                + terrain[INVERSE_METRIC_YY, i] * force_y
            )
            if h > film:
                acc_x -= kappa * h * terrain[METRIC_X, i]
                acc_y -= kappa * h * terrain[METRIC_Y, i]

            h_new = max(h + dt * d_h, 0.0)
            px = qx[i] + dt * (adv_x + acc_x)
            py = qy[i] + dt * (adv_y + acc_y)
            thickness_new[i] = h_new
            qx_new[i] = px
            qy_new[i] = py
            if h_new > 0.0:
                un = px / h_new
                vn = py / h_new
                w = un * terrain[SLOPE_X, i] + vn * terrain[SLOPE_Y, i]
                speed_new[i] = math.sqrt(un * un + vn * vn + w * w)
            else:
                speed_new[i] = 0.0
            normal_load[i] = max(
                terrain[NORMAL_GRAVITY, i]
                + centripetal * terrain[COSINE, i] * kappa,
                0.0,
            )
    return outflow


@nb.njit(**_PAR)
def desingularised_velocity(n_cols, thickness, qx, qy, film, u, v):
    """Velocities ``u = sqrt(2) H q / sqrt(H^4 + max(H^4, eps^4))``.

    Kurganov & Petrova (2007): equal to ``q / H`` for ``H >= eps`` and going
    smoothly to zero in thinner films. The momentum is reset to ``H u`` so
    that films carry no spurious speed.
    """
    n_rows = thickness.size // n_cols
    film4 = film**4
    root2 = math.sqrt(2.0)
    for row in nb.prange(n_rows):
        for i in range(row * n_cols, (row + 1) * n_cols):
            h = thickness[i]
            if h <= 0.0:
                u[i] = 0.0
                v[i] = 0.0
                qx[i] = 0.0
                qy[i] = 0.0
                continue
            h4 = h * h * h * h
            factor = root2 * h / math.sqrt(h4 + max(h4, film4))
            u[i] = factor * qx[i]
            v[i] = factor * qy[i]
            qx[i] = h * u[i]
            qy[i] = h * v[i]


@nb.njit(inline="always", **_JIT)
def _derivative(values, i, stride, spacing, usable_low, usable_high):
    if usable_low and usable_high:
        return (values[i + stride] - values[i - stride]) / (2.0 * spacing)
    if usable_high:
        return (values[i + stride] - values[i]) / spacing
    if usable_low:
        return (values[i] - values[i - stride]) / spacing
    return 0.0


@nb.njit(**_PAR)
def velocity_gradients(n_cols, dx, dy, thickness, u, v, kind, film, gradients):
    """Velocity gradients at wet evolved nodes, ``gradients[0:4] = du/dx,
    du/dy, dv/dx, dv/dy``; central, one-sided next to dry or non-evolved
    nodes, zero at dry nodes."""
    n_rows = thickness.size // n_cols
    for row in nb.prange(n_rows):
        for i in range(row * n_cols, (row + 1) * n_cols):
            if kind[i] != ACTIVE or thickness[i] <= film:
                gradients[0, i] = 0.0
                gradients[1, i] = 0.0
                gradients[2, i] = 0.0
                gradients[3, i] = 0.0
                continue
            west = kind[i - 1] == ACTIVE and thickness[i - 1] > film
            east = kind[i + 1] == ACTIVE and thickness[i + 1] > film
            south = kind[i - n_cols] == ACTIVE and thickness[i - n_cols] > film
            north = kind[i + n_cols] == ACTIVE and thickness[i + n_cols] > film
            gradients[0, i] = _derivative(u, i, 1, dx, west, east)
            gradients[1, i] = _derivative(u, i, n_cols, dy, south, north)
            gradients[2, i] = _derivative(v, i, 1, dx, west, east)
            gradients[3, i] = _derivative(v, i, n_cols, dy, south, north)


@nb.njit(**_PAR)
def mark_static(n_cols, thickness, qx, qy, factor, kind, film, static):
    """Flag wet cells that were at rest and that friction keeps at rest."""
    n_rows = thickness.size // n_cols
    count = 0
    for row in nb.prange(n_rows):
        for i in range(row * n_cols, (row + 1) * n_cols):
            is_static = (
                kind[i] == ACTIVE
                and thickness[i] > film
                and qx[i] == 0.0
                and qy[i] == 0.0
                and factor[i] == 0.0
            )
            static[i] = is_static
            count += is_static
    return count


@nb.njit(**_PAR)
def combine_stage(
    n_cols, keep, thickness_old, qx_old, qy_old, thickness_new, qx_new, qy_new,
    factor, static, kind, thickness, qx, qy,
):  # fmt: skip
    """``state = keep * old + (1 - keep) * (new with friction factor)``.

    ``keep`` is 0 for the first SSP-RK2 stage and 1/2 for the second.
    """
    n_rows = thickness.size // n_cols
    for row in nb.prange(n_rows):
        for i in range(row * n_cols, (row + 1) * n_cols):
            if kind[i] != ACTIVE:
                continue
            f = 0.0 if static[i] else factor[i]
            thickness[i] = keep * thickness_old[i] + (1.0 - keep) * thickness_new[i]
            qx[i] = keep * qx_old[i] + (1.0 - keep) * f * qx_new[i]
            qy[i] = keep * qy_old[i] + (1.0 - keep) * f * qy_new[i]


@nb.njit(**_PAR)
def update_peaks(
    n_cols, time, thickness, u, v, terrain, kind, density, arrival_depth,
    max_depth, max_speed, max_pressure, max_momentum_flux, arrival_time,
):  # fmt: skip
    """Running hazard maps from the current state (bed-normal depth h = c H)."""
    n_rows = thickness.size // n_cols
    for row in nb.prange(n_rows):
        for i in range(row * n_cols, (row + 1) * n_cols):
            if kind[i] != ACTIVE:
                continue
            depth = terrain[COSINE, i] * thickness[i]
            ui = u[i]
            vi = v[i]
            w = ui * terrain[SLOPE_X, i] + vi * terrain[SLOPE_Y, i]
            speed2 = ui * ui + vi * vi + w * w
            max_depth[i] = max(max_depth[i], depth)
            max_speed[i] = max(max_speed[i], math.sqrt(speed2))
            max_pressure[i] = max(max_pressure[i], density * speed2)
            max_momentum_flux[i] = max(max_momentum_flux[i], depth * speed2)
            if depth > arrival_depth and np.isnan(arrival_time[i]):
                arrival_time[i] = time
