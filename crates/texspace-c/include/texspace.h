/*
 * texspace.h - the transformation between a triangle's positional space and
 * its texture space (K. Wu, HP Labs report HPL-1999-103, 1999), and light
 * directions carried into texture space.
 *
 * C99, usable from C++. Link with libtexspace (pkg-config texspace, or CMake
 * find_package(texspace) and the target texspace::texspace).
 *
 * Conventions (the same in every texspace front end):
 * - edges d0 = c1 - c0, d1 = c2 - c1, q0 = p1 - p0, q1 = p2 - p1 (Eq. 2);
 *   n = q0 x q1; delta = ds0*dt1 - ds1*dt0 (Eq. 13), signed;
 * - the positional normal always maps to +u: a mirrored UV layout
 *   (delta < 0) gives a matrix with a negative determinant;
 * - matrices are row-major; a direction transforms as L'' = M * L.
 *
 * Every function checks all of its arguments before it writes anything: on
 * error it returns a negative TEXSPACE_ERROR_* code, leaves every output
 * untouched, and texspace_last_error() says what is wrong (the argument, and
 * the triangle or vertex). A caller that would rather not pay for the scans
 * this needs sets TEXSPACE_FLAG_SINGLE_PASS in options->flags (see there). Results are those of the Rust library bit for bit
 * (its SIMD paths included) and do not depend on the thread count.
 * Inputs and outputs must not overlap.
 */
#ifndef TEXSPACE_H
#define TEXSPACE_H

#include <stddef.h>
#include <stdint.h>

/* The version of this header; texspace_version() gives the library's. */
#define TEXSPACE_VERSION "0.1.0"
#define TEXSPACE_VERSION_MAJOR 0
#define TEXSPACE_VERSION_MINOR 1
#define TEXSPACE_VERSION_PATCH 0

/* Return codes. 0 is success; every error is negative. */
#define TEXSPACE_OK 0
/* A pointer that must not be NULL is NULL. */
#define TEXSPACE_ERROR_NULL (-1)
/* A triangle refers to a vertex >= vertex_count. */
#define TEXSPACE_ERROR_INDEX_OUT_OF_RANGE (-2)
/* A vertex coordinate (of any vertex below vertex_count) or a light is infinite or NaN. */
#define TEXSPACE_ERROR_NON_FINITE (-3)
/* A field of texspace_options is outside its domain (the message names it). */
#define TEXSPACE_ERROR_BAD_OPTION (-4)
/* options->size is neither sizeof(texspace_options) of this library's version nor 24, the
 * size of the first layout (without flags), which is still accepted. */
#define TEXSPACE_ERROR_OPTIONS_SIZE (-5)
/* Counts, strides or lights that do not fit together: a soup whose vertex count is not
 * 3 * triangle_count, a stride smaller than one element, a zero light direction, a size
 * that overflows. */
#define TEXSPACE_ERROR_BAD_ARGUMENT (-6)
/* Scratch memory (for interleaved or misaligned arrays) could not be allocated. */
#define TEXSPACE_ERROR_OUT_OF_MEMORY (-7)
/* A failure inside the library (a thread pool that could not start, a caught bug). */
#define TEXSPACE_ERROR_INTERNAL (-8)

/* Per-triangle status codes written to the status arrays (SPEC section 6). A status other
 * than 0 comes with a finite fallback matrix: the identity, or for degenerate texture
 * coordinates on a good triangle the orthonormal frame with rows q0^, n^ x q0^, n^. */
#define TEXSPACE_STATUS_OK 0
#define TEXSPACE_STATUS_DEGENERATE_POSITIONS 1 /* positions collinear or coincident */
#define TEXSPACE_STATUS_DEGENERATE_UVS 2       /* texture coordinates collinear or coincident (1|2 = 3: both) */
#define TEXSPACE_STATUS_NON_FINITE 4           /* never returned here: non-finite input is an error */
#define TEXSPACE_STATUS_OUT_OF_RANGE 8         /* inputs finite, but the result overflowed or underflowed */

/* Per-vertex status bits written by texspace_vertex_frames_*; 0: every incident triangle was OK. */
#define TEXSPACE_VERTEX_BORROWED 1 /* some incident triangles were degenerate; the frame comes from the others */
#define TEXSPACE_VERTEX_FALLBACK 2 /* every incident triangle was degenerate: the mean of their fallbacks, b/a = 1 */
#define TEXSPACE_VERTEX_SPLIT 4    /* the input vertex had triangles of both signs of delta; this is one of its copies */

/* The largest options->threads. */
#define TEXSPACE_MAX_THREADS 1024

/* options->flags bits.
 * TEXSPACE_FLAG_SINGLE_PASS: check the input during the computation instead of scanning it
 * first, for the speed of the Rust call (the scans cost 10-40 % of a per-triangle call on
 * large meshes). Results on valid input are the same bit for bit. What changes: an index out
 * of range is still an error (TEXSPACE_ERROR_INDEX_OUT_OF_RANGE, naming the triangle), but the
 * outputs may then be partly written; a non-finite vertex coordinate is not an error but the
 * status TEXSPACE_STATUS_NON_FINITE of the triangles that use the vertex (the identity frame),
 * as in the Rust library. The per-vertex functions compute before they write, so with this
 * flag they still write nothing on error. */
#define TEXSPACE_FLAG_SINGLE_PASS 1u

#ifdef __cplusplus
extern "C" {
#endif

/* The rule for the normal scale b/a: how long the positional normal is in texture space,
 * relative to its image along +u. All rules agree for isotropic bindings. With l0 >= l1 the
 * eigenvalues of the in-plane metric (Eq. 22):
 * TEXSPACE_RULE_ESTIMATE: sqrt((h + x) / 2) (Eq. 24), the default; no eigenvalues needed;
 * TEXSPACE_RULE_ISOTROPIC: |q0| / |d0| (Eq. 18), meaningful only for isotropic bindings;
 * TEXSPACE_RULE_LOWER / _UPPER: sqrt(l1) / sqrt(l0) (Eq. 23);
 * TEXSPACE_RULE_ARITHMETIC / _GEOMETRIC / _HARMONIC: the means of sqrt(l0) and sqrt(l1);
 * TEXSPACE_RULE_FIXED: options->fixed_scale. */
typedef enum
{
	TEXSPACE_RULE_ESTIMATE,
	TEXSPACE_RULE_ISOTROPIC,
	TEXSPACE_RULE_LOWER,
	TEXSPACE_RULE_UPPER,
	TEXSPACE_RULE_ARITHMETIC,
	TEXSPACE_RULE_GEOMETRIC,
	TEXSPACE_RULE_HARMONIC,
	TEXSPACE_RULE_FIXED
} texspace_rule;

/* Which matrix a frame is.
 * TEXSPACE_MODE_DIRECTION: M = (B^-1)^T (Eq. 14), rows dp/ds, dp/dt, (b/a) n^: directions carried
 *   like normals, the paper's matrix for light and view directions;
 * TEXSPACE_MODE_VECTOR: B (Eq. 10), rows grad s, grad t, (a/b) n^: directions carried like tangent
 *   vectors (with normals carried by M and lights by B, N.L is preserved). */
typedef enum
{
	TEXSPACE_MODE_DIRECTION,
	TEXSPACE_MODE_VECTOR
} texspace_mode;

/* How frames are computed. Fill it with texspace_options_default, then change fields. */
typedef struct texspace_options
{
	uint32_t size;       /* sizeof(texspace_options), set by texspace_options_default: the ABI version */
	texspace_rule rule;  /* the b/a rule; default TEXSPACE_RULE_ESTIMATE */
	float fixed_scale;   /* b/a for TEXSPACE_RULE_FIXED: positive and finite; ignored otherwise */
	float depth;         /* multiplier on b/a (bump depth): positive and finite; default 1 */
	texspace_mode mode;  /* M or B; default TEXSPACE_MODE_DIRECTION */
	uint32_t threads;    /* 0: all cores (a shared pool); n <= TEXSPACE_MAX_THREADS: a pool of n for the call */
	uint32_t flags;      /* TEXSPACE_FLAG_* bits; default 0 (every input scanned before anything is written) */
} texspace_options;

/**
 * Fills options with the defaults: the current size, TEXSPACE_RULE_ESTIMATE, fixed_scale 1,
 * depth 1, TEXSPACE_MODE_DIRECTION, threads 0, flags 0.
 *
 * options: the struct to fill; NULL does nothing.
 */
void texspace_options_default(texspace_options* options);

/**
 * Per-triangle texture frames: for each triangle the row-major 3x3 matrix M (rows dp/ds,
 * dp/dt, (b/a) n^) or, in TEXSPACE_MODE_VECTOR, B, and its status.
 * Returns TEXSPACE_OK or a negative TEXSPACE_ERROR_* code (nothing written then).
 *
 * frames: 9 * triangle_count floats, overwritten; may be NULL only when triangle_count is 0
 * status: triangle_count TEXSPACE_STATUS_* codes, overwritten; may be NULL
 * indices: 3 * triangle_count vertex indices, each < vertex_count; NULL: consecutive triples (vertex_count == 3 * triangle_count)
 * positions: xyz of each vertex, position_stride bytes apart; may be NULL only when vertex_count is 0
 * position_stride: bytes between consecutive positions, >= 12; 0: tightly packed (12); any alignment
 * uvs: st of each vertex, uv_stride bytes apart (may point into the same buffer as positions)
 * uv_stride: bytes between consecutive uvs, >= 8; 0: tightly packed (8); any alignment
 * vertex_count: number of vertices; every coordinate of each must be finite (TEXSPACE_FLAG_SINGLE_PASS: see there)
 * options: rule, depth, mode, threads; NULL: the defaults
 */
int texspace_frames_f32(float* frames, uint8_t* status, const uint32_t* indices, size_t triangle_count,
    const float* positions, size_t position_stride, const float* uvs, size_t uv_stride,
    size_t vertex_count, const texspace_options* options);

/**
 * texspace_frames_f32 in double precision (no SIMD lanes; strides are at least 24 and 16).
 *
 * frames: 9 * triangle_count doubles, overwritten; may be NULL only when triangle_count is 0
 * status, indices, vertex_count, options: as texspace_frames_f32
 * positions, position_stride: xyz doubles, stride >= 24 bytes or 0 (packed)
 * uvs, uv_stride: st doubles, stride >= 16 bytes or 0 (packed)
 */
int texspace_frames_f64(double* frames, uint8_t* status, const uint32_t* indices, size_t triangle_count,
    const double* positions, size_t position_stride, const double* uvs, size_t uv_stride,
    size_t vertex_count, const texspace_options* options);

/**
 * Unit texture-space light directions for every triangle and light: normalize(M * L) (or with
 * B in TEXSPACE_MODE_VECTOR), by the paper's fastest sequence for the number of lights
 * (Table 1: deferred scaling below three lights, folded from three on). A point light uses the
 * direction from the triangle's centroid to the light; a zero result is +u (0, 0, 1).
 * A degenerate triangle uses its fallback matrix.
 * Returns TEXSPACE_OK or a negative TEXSPACE_ERROR_* code (nothing written then).
 *
 * directions: 3 * light_count * triangle_count floats, overwritten; light k of triangle t at
 *   3 * (t * light_count + k); may be NULL only when that count is 0
 * status: triangle_count TEXSPACE_STATUS_* codes, overwritten; may be NULL
 * lights: 3 * light_count floats, packed: directions (finite, non-zero; need not be unit) or
 *   positions (finite) when point_lights; may be NULL only when light_count is 0
 * light_count: number of lights (0 writes only status)
 * point_lights: 0: directional lights; non-zero: point lights
 * indices, triangle_count, positions, position_stride, uvs, uv_stride, vertex_count, options:
 *   as texspace_frames_f32
 */
int texspace_lights_f32(float* directions, uint8_t* status, const float* lights, size_t light_count, int point_lights,
    const uint32_t* indices, size_t triangle_count,
    const float* positions, size_t position_stride, const float* uvs, size_t uv_stride,
    size_t vertex_count, const texspace_options* options);

/**
 * texspace_lights_f32 in double precision (no SIMD lanes; strides as texspace_frames_f64).
 */
int texspace_lights_f64(double* directions, uint8_t* status, const double* lights, size_t light_count, int point_lights,
    const uint32_t* indices, size_t triangle_count,
    const double* positions, size_t position_stride, const double* uvs, size_t uv_stride,
    size_t vertex_count, const texspace_options* options);

/**
 * The full affine forms (Eq. 5, 9, 11) as row-major 4x4 matrices: A = [B E; 0 1], which maps
 * homogeneous points to texture space (A * p_i = (s_i, t_i, 0, 1)), or (A^-1)^T = [M 0; -E^T M 1],
 * which maps planes. options->mode is ignored. A triangle whose status is not 0 gets the forms
 * built on its fallback matrix.
 * Returns TEXSPACE_OK or a negative TEXSPACE_ERROR_* code (nothing written then).
 *
 * matrices: 16 * triangle_count floats, overwritten; may be NULL only when triangle_count is 0
 * status: triangle_count TEXSPACE_STATUS_* codes, overwritten; may be NULL
 * inverse_transpose: 0: A; non-zero: (A^-1)^T
 * indices, triangle_count, positions, position_stride, uvs, uv_stride, vertex_count, options:
 *   as texspace_frames_f32
 */
int texspace_affine_f32(float* matrices, uint8_t* status, int inverse_transpose,
    const uint32_t* indices, size_t triangle_count,
    const float* positions, size_t position_stride, const float* uvs, size_t uv_stride,
    size_t vertex_count, const texspace_options* options);

/**
 * texspace_affine_f32 in double precision (strides as texspace_frames_f64).
 */
int texspace_affine_f64(double* matrices, uint8_t* status, int inverse_transpose,
    const uint32_t* indices, size_t triangle_count,
    const double* positions, size_t position_stride, const double* uvs, size_t uv_stride,
    size_t vertex_count, const texspace_options* options);

/**
 * Per-vertex frames: for each vertex the angle-weighted mean of the rows of M over its triangles
 * (dp/ds, dp/dt, b/a; the normal as the normalised weighted sum), the matrix [dp/ds; dp/dt; (b/a) n^].
 * Corners pool only within one connected fan of triangles around the vertex, of one sign of delta,
 * never across triangles whose normals are more than 90 degrees apart: a vertex used by several such
 * fans is split, one copy each, so the output is re-indexed (new vertices in input order, the copies
 * of one input vertex adjacent; vertices no triangle uses are dropped). Degenerate triangles
 * contribute nothing where a vertex has other triangles. options->mode must be
 * TEXSPACE_MODE_DIRECTION. Returns TEXSPACE_OK or a negative TEXSPACE_ERROR_* code (nothing written then).
 *
 * frames: room for 9 * 3 * triangle_count floats; the first 9 * *out_vertex_count are written
 * vertex_status: room for 3 * triangle_count TEXSPACE_VERTEX_* bit sets; may be NULL
 * remap: room for 3 * triangle_count: the input vertex each output vertex copies; may be NULL
 * vertex_indices: 3 * triangle_count indices over the output vertices, triangles in input order; may be NULL
 * out_vertex_count: receives the number of output vertices (<= 3 * triangle_count); not NULL
 * indices, triangle_count, positions, position_stride, uvs, uv_stride, vertex_count, options:
 *   as texspace_frames_f32
 */
int texspace_vertex_frames_f32(float* frames, uint8_t* vertex_status, uint32_t* remap, uint32_t* vertex_indices,
    size_t* out_vertex_count, const uint32_t* indices, size_t triangle_count,
    const float* positions, size_t position_stride, const float* uvs, size_t uv_stride,
    size_t vertex_count, const texspace_options* options);

/**
 * texspace_vertex_frames_f32 in double precision (strides as texspace_frames_f64).
 */
int texspace_vertex_frames_f64(double* frames, uint8_t* vertex_status, uint32_t* remap, uint32_t* vertex_indices,
    size_t* out_vertex_count, const uint32_t* indices, size_t triangle_count,
    const double* positions, size_t position_stride, const double* uvs, size_t uv_stride,
    size_t vertex_count, const texspace_options* options);

/**
 * The message of this thread's last failed call, naming the function, the argument and the
 * triangle or vertex; "" before any failure. Thread-local; never NULL; valid until this
 * thread's next failed call. A successful call leaves it as it was.
 */
const char* texspace_last_error(void);

/**
 * The library's version, "MAJOR.MINOR.PATCH" (compare with TEXSPACE_VERSION). Never NULL.
 */
const char* texspace_version(void);

/**
 * A short name for a status code ("ok", "degenerate uvs", ...); "invalid status" for a value
 * that is not a status. Never NULL; static.
 */
const char* texspace_status_name(uint32_t status);

#ifdef __cplusplus
} /* extern "C" */
#endif

#endif /* TEXSPACE_H */
