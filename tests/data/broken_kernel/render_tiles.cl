/* Deliberately broken: the CLI test checks that a build failure reports the full log. */
__kernel void render_tiles(__global float* out) { out[0] = this_is_not_declared; }
