"""Example user smoothing-length routine for *SECTION_SPH_USER.

Name it in the run as ``user_h_example:h_from_density`` (the module is looked
up in the deck's folder).  sphdyna compiles it with numba.njit, so keep to
plain loops and numpy on the arrays it gets.

Signature (every array C-contiguous float64, N particles, x and v [N, dim]):
    func(t, dt, h, divv, rho, mass, x, v, h0, out_h)
Write the new h of each particle into out_h; HMIN*h0 <= h <= HMAX*h0 is
applied afterwards by the engine, and only particles of *SECTION_SPH_USER
sections that are active take the value.
"""

ETA = 1.2  # h = ETA * (particle volume)^(1/d): ETA plays the role of CSLH


def h_from_density(t, dt, h, divv, rho, mass, x, v, h0, out_h):
    inv_d = 1.0 / x.shape[1]
    for i in range(out_h.shape[0]):
        out_h[i] = ETA * (mass[i] / rho[i]) ** inv_d
