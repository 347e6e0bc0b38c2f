/* Where a node lands on the screen, shared by the host binning (host/render/frame_setup.cpp)
 * and the device binning (bin_tiles.cl): the pixel rectangle whose rays may meet a support
 * sphere, and the depth key that orders every tile list front to back.
 * No include guard: the C++ side includes it once per precision namespace.
 *
 * Both are written with explicit products and sums (no dot, and bin_tiles.cl turns
 * contraction off), so the host's float build and the device compute the same bits: the
 * device's lists equal the host's, entry for entry. */

/* Depth along the view axis where the support of a node (camera-relative centre c, radius r)
 * begins. Tile lists run in increasing (key, node index); ray_gather's early exit relies on it. */
BC_FN real node_depth_key(BC_CONSTANT const RenderParams* p, real cx, real cy, real cz, real r)
{
  real d = cx * (real)p->forward.x;
  d = d + cy * (real)p->forward.y;
  d = d + cz * (real)p->forward.z;
  return d - r;
}

/* Slope range [lo, hi] of the tangents from the camera to a circle at (a, z), radius r,
 * z > r: u = (a z -+ r sqrt(a^2 + z^2 - r^2)) / (z^2 - r^2). *err bounds the rounding error of
 * lo and hi (a few ulps of each term, amplified by the cancellation in z^2 - r^2). */
BC_FN void tangent_slopes(real a, real z, real r, real* lo, real* hi, real* err)
{
  real d = z * z - r * r;
  real s = sqrt(a * a + d);
  real az = a * z, rs = r * s;
  *lo = (az - rs) / d;
  *hi = (az + rs) / d;
  *err = 16 * BC_REAL_EPS * ((fabs(az) + rs) / d) * (1 + (z * z + r * r) / d);
}

/* The pixel rectangle rect[0..3] = i0, i1, j0, j1 (inclusive) whose rays may meet the sphere
 * with camera-relative centre c and radius r; 0 when no pixel's ray can. Conservative in the
 * precision it runs in: the centre's rounding in the camera basis is absorbed by a larger
 * sphere, the formula's by its error bound, and one pixel of margin is added on each side. */
BC_FN int sphere_pixel_rect(BC_CONSTANT const RenderParams* p, real cx, real cy, real cz, real r, int* rect)
{
  int W = p->width, H = p->height;
  real x = cx * (real)p->right.x;
  x = x + cy * (real)p->right.y;
  x = x + cz * (real)p->right.z;
  real y = cx * (real)p->up.x;
  y = y + cy * (real)p->up.y;
  y = y + cz * (real)p->up.z;
  real z = cx * (real)p->forward.x;
  z = z + cy * (real)p->forward.y;
  z = z + cz * (real)p->forward.z;
  /* Each coordinate is off by at most a few ulps of |c|: grow the sphere by that much. */
  real e = 8 * BC_REAL_EPS * (fabs(cx) + fabs(cy) + fabs(cz));
  real R = (r + e) * (1 + 4 * BC_REAL_EPS);
  rect[0] = 0;
  rect[1] = W - 1;
  rect[2] = 0;
  rect[3] = H - 1;
  if (z + R < 0) return 0;        /* entirely behind the camera: rays only go forward */
  if (z <= R * BC_REAL(1.001)) return 1; /* reaches (or nearly) the camera plane: unbounded image */
  real ulo, uhi, uerr, vlo, vhi, verr;
  tangent_slopes(x, z, R, &ulo, &uhi, &uerr);
  tangent_slopes(y, z, R, &vlo, &vhi, &verr);
  real sx = (real)p->tan_half_fov * (real)p->aspect, sy = (real)p->tan_half_fov;
  /* pixel i's ray has u = (2(i + 0.5)/W - 1) sx */
  real hw = BC_REAL(0.5) * (real)W, hh = BC_REAL(0.5) * (real)H;
  real fi0 = ((ulo - uerr) / sx + 1) * hw - BC_REAL(0.5), fi1 = ((uhi + uerr) / sx + 1) * hw - BC_REAL(0.5);
  real fj0 = (1 - (vhi + verr) / sy) * hh - BC_REAL(0.5), fj1 = (1 - (vlo - verr) / sy) * hh - BC_REAL(0.5);
  /* the pixel conversion's own rounding, relative to the image size */
  real pe = 8 * BC_REAL_EPS * (real)(W + H);
  fi0 -= pe, fj0 -= pe, fi1 += pe, fj1 += pe;
  if (fi0 != fi0 || fi1 != fi1 || fj0 != fj0 || fj1 != fj1) return 1; /* NaN: keep the whole screen */
  if (fi1 < -1 || fj1 < -1 || fi0 > (real)W || fj0 > (real)H) return 0;
  /* clamp before converting: a float outside int's range must not reach the cast */
  fi0 = fmax(fi0, BC_REAL(-2));
  fj0 = fmax(fj0, BC_REAL(-2));
  fi1 = fmin(fi1, (real)W + 1);
  fj1 = fmin(fj1, (real)H + 1);
  int i0 = (int)floor(fi0) - 1, i1 = -(int)floor(-fi1) + 1;
  int j0 = (int)floor(fj0) - 1, j1 = -(int)floor(-fj1) + 1;
  rect[0] = i0 > 0 ? i0 : 0;
  rect[1] = i1 < W - 1 ? i1 : W - 1;
  rect[2] = j0 > 0 ? j0 : 0;
  rect[3] = j1 < H - 1 ? j1 : H - 1;
  return rect[0] <= rect[1] && rect[2] <= rect[3];
}
