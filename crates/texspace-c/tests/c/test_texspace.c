/*
 * The C interface against the Rust core and against SPEC section 9.
 *
 *   test_texspace VECTORS.bin
 *
 * VECTORS.bin comes from `cargo run -p texspace-c --example vectors`: random
 * meshes with the outputs the Rust core computes for them. Every case is run
 * through the C ABI in four memory layouts (packed with stride 0, packed with
 * explicit strides and no status array, an interleaved vertex buffer, and a
 * byte-packed interleaved buffer where positions, uvs, indices, lights and the
 * output all sit at odd addresses) and must match bit for bit. Then the SPEC
 * section 9 triangle by hand, every error code (with nothing written), and
 * the thread-local error message.
 */
#define _POSIX_C_SOURCE 200809L
#include "texspace.h"

#include <float.h>
#include <math.h>
#include <pthread.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int failures = 0;
static int checks = 0;

#define CHECK(cond, ...)                                                   \
	do                                                                     \
	{                                                                      \
		checks++;                                                          \
		if (!(cond))                                                       \
		{                                                                  \
			failures++;                                                    \
			fprintf(stderr, "FAIL %s:%d: ", __FILE__, __LINE__);          \
			fprintf(stderr, __VA_ARGS__);                                  \
			fputc('\n', stderr);                                           \
		}                                                                  \
	} while (0)

static void* xmalloc(size_t n)
{
	void* p = malloc(n ? n : 1);
	if (!p)
	{
		fprintf(stderr, "out of memory\n");
		exit(2);
	}
	return p;
}

/* ---- the vectors file ---------------------------------------------------- */

typedef struct
{
	uint32_t kind; /* 0 frames, 1 lights, 2 affine */
	uint32_t scalar; /* 4 or 8 */
	uint32_t rule;
	float fixed_scale, depth;
	uint32_t mode, threads, indexed;
	uint64_t t, v;
	uint32_t nlights, flag;
	const unsigned char *positions, *uvs, *indices, *lights, *expected, *status;
	size_t out_count; /* scalars */
} vcase;

static const unsigned char* cursor;
static const unsigned char* end;

static void take(void* dst, size_t n)
{
	if ((size_t)(end - cursor) < n)
	{
		fprintf(stderr, "vectors file truncated\n");
		exit(2);
	}
	memcpy(dst, cursor, n);
	cursor += n;
}

static const unsigned char* skip(size_t n)
{
	const unsigned char* p = cursor;
	if ((size_t)(end - cursor) < n)
	{
		fprintf(stderr, "vectors file truncated\n");
		exit(2);
	}
	cursor += n;
	return p;
}

static void read_case(vcase* c)
{
	take(&c->kind, 4);
	take(&c->scalar, 4);
	take(&c->rule, 4);
	take(&c->fixed_scale, 4);
	take(&c->depth, 4);
	take(&c->mode, 4);
	take(&c->threads, 4);
	take(&c->indexed, 4);
	take(&c->t, 8);
	take(&c->v, 8);
	take(&c->nlights, 4);
	take(&c->flag, 4);
	c->positions = skip((size_t)c->v * 3 * c->scalar);
	c->uvs = skip((size_t)c->v * 2 * c->scalar);
	c->indices = c->indexed ? skip((size_t)c->t * 12) : NULL;
	c->lights = skip((size_t)c->nlights * 3 * c->scalar);
	c->out_count = (size_t)c->t * (c->kind == 0 ? 9 : c->kind == 1 ? 3 * c->nlights : 16);
	c->expected = skip(c->out_count * c->scalar);
	c->status = skip((size_t)c->t);
}

/* One call of the function the case names; every pointer as given. */
static int call(const vcase* c, void* out, uint8_t* status, const uint32_t* ix, const void* pos, size_t ps,
    const void* uv, size_t us, const void* lights, const texspace_options* o)
{
	size_t t = (size_t)c->t, v = (size_t)c->v;
	int flag = (int)c->flag;
	if (c->scalar == 4)
	{
		if (c->kind == 0)
			return texspace_frames_f32((float*)out, status, ix, t, (const float*)pos, ps, (const float*)uv, us, v, o);
		if (c->kind == 1)
			return texspace_lights_f32((float*)out, status, (const float*)lights, c->nlights, flag, ix, t,
			    (const float*)pos, ps, (const float*)uv, us, v, o);
		return texspace_affine_f32((float*)out, status, flag, ix, t, (const float*)pos, ps, (const float*)uv, us, v, o);
	}
	if (c->kind == 0)
		return texspace_frames_f64((double*)out, status, ix, t, (const double*)pos, ps, (const double*)uv, us, v, o);
	if (c->kind == 1)
		return texspace_lights_f64((double*)out, status, (const double*)lights, c->nlights, flag, ix, t,
		    (const double*)pos, ps, (const double*)uv, us, v, o);
	return texspace_affine_f64((double*)out, status, flag, ix, t, (const double*)pos, ps, (const double*)uv, us, v, o);
}

static const char* layout_names[4] = {"packed (stride 0)", "packed (explicit strides, status NULL)",
    "interleaved vertex buffer", "byte-packed interleaved, odd addresses"};

static int run_layout(const vcase* c, int layout, int index)
{
	size_t s = c->scalar, v = (size_t)c->v, t = (size_t)c->t;
	size_t out_bytes = c->out_count * s;
	texspace_options o;
	unsigned char *vb, *outb, *ixb = NULL, *lb;
	const void *pos, *uv, *lights;
	const uint32_t* ix = NULL;
	unsigned char* out;
	uint8_t* status = xmalloc(t + 1);
	size_t ps, us, i;
	int r, ok = 1;

	texspace_options_default(&o);
	o.rule = (texspace_rule)c->rule;
	o.fixed_scale = c->fixed_scale;
	o.depth = c->depth;
	o.mode = (texspace_mode)c->mode;
	o.threads = c->threads;

	if (layout < 2)
	{
		vb = xmalloc(v * 5 * s);
		memcpy(vb, c->positions, v * 3 * s);
		memcpy(vb + v * 3 * s, c->uvs, v * 2 * s);
		pos = vb;
		uv = vb + v * 3 * s;
		ps = layout == 0 ? 0 : 3 * s;
		us = layout == 0 ? 0 : 2 * s;
	}
	else if (layout == 2)
	{
		/* xyz, one scalar of padding, st, two more: a 32- or 64-byte vertex */
		ps = us = 8 * s;
		vb = xmalloc(v * 8 * s);
		memset(vb, 0xee, v * 8 * s);
		for (i = 0; i < v; i++)
		{
			memcpy(vb + i * ps, c->positions + i * 3 * s, 3 * s);
			memcpy(vb + i * ps + 4 * s, c->uvs + i * 2 * s, 2 * s);
		}
		pos = vb;
		uv = vb + 4 * s;
	}
	else
	{
		/* 1 byte, then per vertex xyz, a byte, st, two bytes: odd strides and addresses.
		 * (The float pointers below are misaligned on purpose; the library reads them
		 * bytewise, which the header allows: "any alignment".) */
		ps = us = 5 * s + 3;
		vb = xmalloc(1 + v * ps);
		memset(vb, 0xee, 1 + v * ps);
		for (i = 0; i < v; i++)
		{
			memcpy(vb + 1 + i * ps, c->positions + i * 3 * s, 3 * s);
			memcpy(vb + 1 + i * ps + 3 * s + 1, c->uvs + i * 2 * s, 2 * s);
		}
		pos = vb + 1;
		uv = vb + 1 + 3 * s + 1;
	}
	if (c->indexed)
	{
		size_t off = layout == 3 ? 2 : 0;
		ixb = xmalloc(t * 12 + off);
		memcpy(ixb + off, c->indices, t * 12);
		ix = (const uint32_t*)(void*)(ixb + off);
	}
	lb = xmalloc(c->nlights * 3 * s + 1);
	memcpy(lb + (layout == 3), c->lights, c->nlights * 3 * s);
	lights = lb + (layout == 3);
	outb = xmalloc(out_bytes + 2);
	memset(outb, 0xa5, out_bytes + 2);
	out = outb + (layout == 3);
	memset(status, 0x5a, t + 1);

	r = call(c, out, layout == 1 ? NULL : status, ix, pos, ps, uv, us, lights, &o);
	if (r != 0)
	{
		CHECK(0, "case %d (%s): returned %d: %s", index, layout_names[layout], r, texspace_last_error());
		ok = 0;
	}
	else
	{
		if (memcmp(out, c->expected, out_bytes) != 0)
		{
			size_t k = 0;
			while (k < out_bytes && out[k] == c->expected[k])
				k++;
			CHECK(0, "case %d (kind %u, f%u, rule %u, mode %u, %s): output differs from the Rust core at byte %zu (triangle %zu)",
			    index, c->kind, 8 * c->scalar, c->rule, c->mode, layout_names[layout], k, k / (out_bytes / t));
			ok = 0;
		}
		if (layout != 1 && memcmp(status, c->status, t) != 0)
		{
			CHECK(0, "case %d (%s): status differs from the Rust core", index, layout_names[layout]);
			ok = 0;
		}
		CHECK(outb[out_bytes + (layout == 3)] == 0xa5 && (layout != 3 || outb[0] == 0xa5), "case %d: wrote outside the output", index);
		CHECK(status[t] == 0x5a, "case %d: wrote past the status", index);
	}
	free(vb);
	free(ixb);
	free(lb);
	free(outb);
	free(status);
	return ok;
}

static void test_vectors(const char* path)
{
	FILE* f = fopen(path, "rb");
	unsigned char* data;
	long size;
	uint32_t n, i, seen_status[9] = {0}, seen_rule[8] = {0}, seen_mode[2] = {0}, seen_kind[3] = {0};
	uint32_t passed = 0, indexed = 0, soup = 0;
	uint32_t probe = 1;
	unsigned char little;
	memcpy(&little, &probe, 1);
	if (!little)
	{
		printf("skipped: the vectors file is little endian and this machine is not\n");
		return;
	}
	if (!f)
	{
		fprintf(stderr, "cannot open %s\n", path);
		exit(2);
	}
	fseek(f, 0, SEEK_END);
	size = ftell(f);
	fseek(f, 0, SEEK_SET);
	data = xmalloc((size_t)size);
	if (fread(data, 1, (size_t)size, f) != (size_t)size)
	{
		fprintf(stderr, "cannot read %s\n", path);
		exit(2);
	}
	fclose(f);
	cursor = data;
	end = data + size;
	CHECK(size > 12 && memcmp(data, "TSVEC1\0\0", 8) == 0, "%s is not a vectors file", path);
	cursor += 8;
	take(&n, 4);
	for (i = 0; i < n; i++)
	{
		vcase c;
		int layout, ok = 1;
		uint64_t k;
		read_case(&c);
		for (layout = 0; layout < 4; layout++)
			ok &= run_layout(&c, layout, (int)i);
		passed += (uint32_t)ok;
		for (k = 0; k < c.t; k++)
			seen_status[c.status[k] < 9 ? c.status[k] : 4]++;
		seen_rule[c.rule % 8]++;
		seen_mode[c.mode % 2]++;
		seen_kind[c.kind % 3]++;
		if (c.indexed)
			indexed++;
		else
			soup++;
	}
	/* The vectors cover what the brief asks for; a generator that stopped would fail here. */
	for (i = 0; i < 8; i++)
		CHECK(seen_rule[i] > 0, "no case with rule %u", i);
	CHECK(seen_mode[0] > 0 && seen_mode[1] > 0, "not both modes");
	CHECK(seen_kind[0] > 0 && seen_kind[1] > 0 && seen_kind[2] > 0, "not frames, lights and affine");
	CHECK(indexed > 0 && soup > 0, "not both soup and indexed");
	CHECK(seen_status[0] && seen_status[1] && seen_status[2] && seen_status[3] && seen_status[8],
	    "not every status: %u %u %u %u %u", seen_status[0], seen_status[1], seen_status[2], seen_status[3], seen_status[8]);
	printf("vectors: %u/%u cases equal to the Rust core bit for bit in 4 layouts "
	       "(statuses 0:%u 1:%u 2:%u 3:%u 8:%u)\n",
	    passed, n, seen_status[0], seen_status[1], seen_status[2], seen_status[3], seen_status[8]);
	free(data);
}

/* ---- SPEC section 9 by hand ------------------------------------------------ */

static const float P9[9] = {0, 0, 0, 2, 0, 0, 0, 1, 0};
static const float C9[6] = {0, 0, 1, 0, 0, 1};

static int near(double a, double b, double tol)
{
	return fabs(a - b) <= tol * (fabs(b) > 1 ? fabs(b) : 1);
}

static void test_worked_example(void)
{
	/* b/a of SPEC section 9: estimate sqrt(2.5), isotropic |q0|/|d0| = 2, lower 1, upper 2,
	 * arithmetic 1.5, geometric sqrt(2), harmonic 4/3, fixed as given. */
	const double ba[8] = {1.5811388300841898, 2, 1, 2, 1.5, 1.4142135623730951, 4.0 / 3.0, 0.75};
	double P9d[9], C9d[6];
	int rule, i, mode;
	for (i = 0; i < 9; i++)
		P9d[i] = P9[i];
	for (i = 0; i < 6; i++)
		C9d[i] = C9[i];
	for (mode = 0; mode < 2; mode++)
		for (rule = 0; rule < 8; rule++)
		{
			texspace_options o;
			float m[9];
			double md[9], a[16];
			uint8_t st = 99, std = 99;
			/* M = diag(2, 1, b/a); B = M^-T = diag(1/2, 1, a/b) */
			double want[9] = {2, 0, 0, 0, 1, 0, 0, 0, ba[rule]};
			texspace_options_default(&o);
			o.rule = (texspace_rule)rule;
			o.fixed_scale = 0.75f;
			o.mode = (texspace_mode)mode;
			if (mode == 1)
			{
				want[0] = 0.5;
				want[8] = 1 / ba[rule];
			}
			CHECK(texspace_frames_f32(m, &st, NULL, 1, P9, 0, C9, 0, 3, &o) == TEXSPACE_OK, "%s", texspace_last_error());
			CHECK(texspace_frames_f64(md, &std, NULL, 1, P9d, 0, C9d, 0, 3, &o) == TEXSPACE_OK, "%s", texspace_last_error());
			CHECK(st == TEXSPACE_STATUS_OK && std == TEXSPACE_STATUS_OK, "status %u %u", st, std);
			for (i = 0; i < 9; i++)
			{
				CHECK(near(m[i], want[i], 4 * FLT_EPSILON), "f32 rule %d mode %d M[%d] = %.9g, want %.9g", rule, mode, i, m[i], want[i]);
				CHECK(near(md[i], want[i], 4 * DBL_EPSILON), "f64 rule %d mode %d M[%d] = %.17g, want %.17g", rule, mode, i, md[i], want[i]);
			}
			/* A = [B E; 0 1] with E = c0 - B p0 = 0 (mode ignored) */
			CHECK(texspace_affine_f64(a, NULL, 0, NULL, 1, P9d, 0, C9d, 0, 3, &o) == TEXSPACE_OK, "%s", texspace_last_error());
			CHECK(near(a[0], 0.5, 4 * DBL_EPSILON) && a[5] == 1 && near(a[10], 1 / ba[rule], 4 * DBL_EPSILON) && a[15] == 1 && a[3] == 0 && a[12] == 0,
			    "A of SPEC 9, rule %d", rule);
			/* (A^-1)^T = [M 0; -E^T M 1] = diag(2, 1, b/a, 1) */
			CHECK(texspace_affine_f64(a, NULL, 1, NULL, 1, P9d, 0, C9d, 0, 3, &o) == TEXSPACE_OK, "%s", texspace_last_error());
			CHECK(a[0] == 2 && a[5] == 1 && near(a[10], ba[rule], 4 * DBL_EPSILON) && a[15] == 1 && a[12] == 0, "(A^-1)^T of SPEC 9, rule %d", rule);
		}
	{
		/* Lights: L = (1, 1, 0) -> M L = (2, 1, 0) -> (2, 1, 0)/sqrt 5; L = (0, 0, 3) -> +u;
		 * a point light at (0, 0, 5) from the centroid (2/3, 1/3, 0). */
		const float L[6] = {1, 1, 0, 0, 0, 3};
		const float pl[3] = {0, 0, 5};
		float d[6], dp[3];
		double r5 = sqrt(5.0), e[3] = {2 * -2.0 / 3, -1.0 / 3, 1.5811388300841898 * 5}, en;
		CHECK(texspace_lights_f32(d, NULL, L, 2, 0, NULL, 1, P9, 0, C9, 0, 3, NULL) == 0, "%s", texspace_last_error());
		CHECK(near(d[0], 2 / r5, 4 * FLT_EPSILON) && near(d[1], 1 / r5, 4 * FLT_EPSILON) && d[2] == 0, "light 0: %g %g %g", d[0], d[1], d[2]);
		CHECK(d[3] == 0 && d[4] == 0 && near(d[5], 1, 2 * FLT_EPSILON), "light 1: %g %g %g", d[3], d[4], d[5]);
		CHECK(texspace_lights_f32(dp, NULL, pl, 1, 1, NULL, 1, P9, 0, C9, 0, 3, NULL) == 0, "%s", texspace_last_error());
		en = sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
		for (i = 0; i < 3; i++)
			CHECK(near(dp[i], e[i] / en, 8 * FLT_EPSILON), "point light [%d] = %.9g, want %.9g", i, dp[i], e[i] / en);
	}
	{
		/* Per-vertex frames of the one triangle: three vertices, each with the triangle's M
		 * (its only triangle; angle weights do not matter), remap the identity. */
		float vf[9 * 6];
		double vd[9 * 6];
		uint8_t vs[6] = {9, 9, 9, 9, 9, 9};
		uint32_t remap[6], vix[3];
		size_t n = 0, nd = 0;
		texspace_options o;
		texspace_options_default(&o);
		o.rule = TEXSPACE_RULE_UPPER;
		CHECK(texspace_vertex_frames_f32(vf, vs, remap, vix, &n, NULL, 1, P9, 0, C9, 0, 3, &o) == 0, "%s", texspace_last_error());
		CHECK(texspace_vertex_frames_f64(vd, NULL, NULL, NULL, &nd, NULL, 1, P9d, 0, C9d, 0, 3, &o) == 0, "%s", texspace_last_error());
		CHECK(n == 3 && nd == 3 && vs[0] == 0 && vs[2] == 0 && vs[3] == 9, "vertex count %zu, status %u", n, vs[0]);
		for (i = 0; i < 3; i++)
		{
			CHECK(remap[i] == (uint32_t)i && vix[i] == (uint32_t)i, "remap / indices of vertex %d", i);
			CHECK(near(vf[9 * i], 2, 4 * FLT_EPSILON) && near(vf[9 * i + 4], 1, 4 * FLT_EPSILON) && near(vf[9 * i + 8], 2, 4 * FLT_EPSILON) &&
			          vf[9 * i + 1] == 0 && vf[9 * i + 3] == 0,
			    "vertex %d frame", i);
			CHECK(near(vd[9 * i], 2, 4 * DBL_EPSILON) && near(vd[9 * i + 8], 2, 4 * DBL_EPSILON), "vertex %d frame (f64)", i);
		}
	}
	printf("SPEC section 9: every rule, both modes, lights, affine forms and vertex frames as derived by hand\n");
}

/* ---- errors ------------------------------------------------------------------ */

static float out_f[64];
static double out_d[64];
static uint8_t out_s[8];

static void fill(void)
{
	memset(out_f, 0xa5, sizeof out_f);
	memset(out_d, 0xa5, sizeof out_d);
	memset(out_s, 0x5a, sizeof out_s);
}

static int untouched(void)
{
	size_t i;
	const unsigned char* p = (const unsigned char*)out_f;
	const unsigned char* q = (const unsigned char*)out_d;
	for (i = 0; i < sizeof out_f; i++)
		if (p[i] != 0xa5)
			return 0;
	for (i = 0; i < sizeof out_d; i++)
		if (q[i] != 0xa5)
			return 0;
	for (i = 0; i < sizeof out_s; i++)
		if (out_s[i] != 0x5a)
			return 0;
	return 1;
}

#define EXPECT_ERROR(code, needle, expr)                                                                   \
	do                                                                                                    \
	{                                                                                                     \
		int r_;                                                                                           \
		fill();                                                                                           \
		r_ = (expr);                                                                                      \
		CHECK(r_ == (code), "%s: returned %d, want %s (%d); message: %s", #expr, r_, #code, code, texspace_last_error()); \
		CHECK(strstr(texspace_last_error(), needle) != NULL, "%s: message \"%s\" lacks \"%s\"", #expr, texspace_last_error(), needle); \
		CHECK(untouched(), "%s: an output was written on error", #expr);                              \
		seen[-(code)] = 1;                                                                                \
	} while (0)

static void* other_thread(void* arg)
{
	float m[9];
	(void)arg;
	/* A failure on this thread must not change the main thread's message. */
	if (texspace_frames_f32(m, NULL, NULL, 1, NULL, 0, C9, 0, 3, NULL) != TEXSPACE_ERROR_NULL)
		return (void*)1;
	return strstr(texspace_last_error(), "positions is NULL") ? NULL : (void*)1;
}

static void test_errors(void)
{
	int seen[9] = {0};
	texspace_options o;
	const uint32_t ix_bad[6] = {0, 1, 2, 0, 3, 1};
	const uint32_t ix[3] = {0, 1, 2};
	float pn[9], cn[6], ln[6];
	const float L[6] = {1, 0, 0, 0, 0, 0};
	double P9d[9], C9d[6];
	size_t i;
	pthread_t th;
	void* thread_result = (void*)1;
	const char* before;
	for (i = 0; i < 9; i++)
		P9d[i] = P9[i];
	for (i = 0; i < 6; i++)
		C9d[i] = C9[i];

	/* NULL where not allowed */
	EXPECT_ERROR(TEXSPACE_ERROR_NULL, "texspace_frames_f32: frames is NULL", texspace_frames_f32(NULL, out_s, NULL, 1, P9, 0, C9, 0, 3, NULL));
	EXPECT_ERROR(TEXSPACE_ERROR_NULL, "positions is NULL", texspace_frames_f32(out_f, out_s, NULL, 1, NULL, 0, C9, 0, 3, NULL));
	EXPECT_ERROR(TEXSPACE_ERROR_NULL, "uvs is NULL", texspace_frames_f64(out_d, out_s, NULL, 1, P9d, 0, NULL, 0, 3, NULL));
	EXPECT_ERROR(TEXSPACE_ERROR_NULL, "lights is NULL", texspace_lights_f32(out_f, out_s, NULL, 2, 0, NULL, 1, P9, 0, C9, 0, 3, NULL));
	EXPECT_ERROR(TEXSPACE_ERROR_NULL, "directions is NULL", texspace_lights_f64(NULL, out_s, P9d + 3, 1, 0, NULL, 1, P9d, 0, C9d, 0, 3, NULL));
	EXPECT_ERROR(TEXSPACE_ERROR_NULL, "matrices is NULL", texspace_affine_f32(NULL, out_s, 0, NULL, 1, P9, 0, C9, 0, 3, NULL));
	EXPECT_ERROR(TEXSPACE_ERROR_NULL, "out_vertex_count is NULL",
	    texspace_vertex_frames_f32(out_f, out_s, NULL, NULL, NULL, NULL, 1, P9, 0, C9, 0, 3, NULL));

	/* an index out of range: triangle 1, corner 1 */
	EXPECT_ERROR(TEXSPACE_ERROR_INDEX_OUT_OF_RANGE, "triangle 1, corner 1 refers to vertex 3, but vertex_count is 3",
	    texspace_frames_f32(out_f, out_s, ix_bad, 2, P9, 0, C9, 0, 3, NULL));
	EXPECT_ERROR(TEXSPACE_ERROR_INDEX_OUT_OF_RANGE, "triangle 1, corner 1",
	    texspace_lights_f32(out_f, out_s, L, 1, 0, ix_bad, 2, P9, 0, C9, 0, 3, NULL));

	/* non-finite coordinates, naming the vertex; and lights */
	memcpy(pn, P9, sizeof pn);
	pn[7] = (float)NAN;
	EXPECT_ERROR(TEXSPACE_ERROR_NON_FINITE, "positions: vertex 2 is", texspace_frames_f32(out_f, out_s, NULL, 1, pn, 0, C9, 0, 3, NULL));
	memcpy(cn, C9, sizeof cn);
	cn[2] = (float)INFINITY;
	EXPECT_ERROR(TEXSPACE_ERROR_NON_FINITE, "uvs: vertex 1 is", texspace_affine_f32(out_f, out_s, 1, ix, 1, P9, 0, cn, 0, 3, NULL));
	memcpy(ln, L, sizeof ln);
	ln[4] = -(float)INFINITY;
	EXPECT_ERROR(TEXSPACE_ERROR_NON_FINITE, "lights: light 1 is", texspace_lights_f32(out_f, out_s, ln, 2, 1, NULL, 1, P9, 0, C9, 0, 3, NULL));
	/* A vertex no triangle uses is checked too (vertex_count declares it). */
	{
		float p4[12], c4[8];
		memcpy(p4, P9, sizeof P9);
		memcpy(c4, C9, sizeof C9);
		p4[9] = p4[10] = p4[11] = (float)NAN;
		c4[6] = c4[7] = 0;
		EXPECT_ERROR(TEXSPACE_ERROR_NON_FINITE, "vertex 3", texspace_frames_f32(out_f, out_s, ix, 1, p4, 0, c4, 0, 4, NULL));
	}

	/* bad options, naming the field */
	texspace_options_default(&o);
	o.rule = (texspace_rule)8;
	EXPECT_ERROR(TEXSPACE_ERROR_BAD_OPTION, "options->rule is 8", texspace_frames_f32(out_f, out_s, NULL, 1, P9, 0, C9, 0, 3, &o));
	texspace_options_default(&o);
	o.mode = (texspace_mode)2;
	EXPECT_ERROR(TEXSPACE_ERROR_BAD_OPTION, "options->mode is 2", texspace_frames_f64(out_d, out_s, NULL, 1, P9d, 0, C9d, 0, 3, &o));
	o.mode = TEXSPACE_MODE_VECTOR;
	{
		size_t n = 77;
		EXPECT_ERROR(TEXSPACE_ERROR_BAD_OPTION, "options->mode is TEXSPACE_MODE_VECTOR",
		    texspace_vertex_frames_f64(out_d, out_s, NULL, NULL, &n, NULL, 1, P9d, 0, C9d, 0, 3, &o));
		CHECK(n == 77, "out_vertex_count written on error");
	}
	texspace_options_default(&o);
	o.depth = 0;
	EXPECT_ERROR(TEXSPACE_ERROR_BAD_OPTION, "options->depth is 0", texspace_lights_f32(out_f, out_s, L, 1, 0, NULL, 1, P9, 0, C9, 0, 3, &o));
	o.depth = (float)NAN;
	EXPECT_ERROR(TEXSPACE_ERROR_BAD_OPTION, "options->depth", texspace_frames_f32(out_f, out_s, NULL, 1, P9, 0, C9, 0, 3, &o));
	o.depth = -(float)INFINITY;
	EXPECT_ERROR(TEXSPACE_ERROR_BAD_OPTION, "options->depth", texspace_affine_f64(out_d, out_s, 0, NULL, 1, P9d, 0, C9d, 0, 3, &o));
	texspace_options_default(&o);
	o.rule = TEXSPACE_RULE_FIXED;
	o.fixed_scale = -1;
	EXPECT_ERROR(TEXSPACE_ERROR_BAD_OPTION, "options->fixed_scale is -1", texspace_frames_f32(out_f, out_s, NULL, 1, P9, 0, C9, 0, 3, &o));
	o.fixed_scale = (float)INFINITY;
	EXPECT_ERROR(TEXSPACE_ERROR_BAD_OPTION, "options->fixed_scale", texspace_frames_f32(out_f, out_s, NULL, 1, P9, 0, C9, 0, 3, &o));
	texspace_options_default(&o);
	o.threads = TEXSPACE_MAX_THREADS + 1;
	EXPECT_ERROR(TEXSPACE_ERROR_BAD_OPTION, "options->threads is 1025", texspace_frames_f32(out_f, out_s, NULL, 1, P9, 0, C9, 0, 3, &o));

	/* an unknown options->size */
	texspace_options_default(&o);
	CHECK(o.size == sizeof(texspace_options), "texspace_options_default sets size %u", o.size);
	o.size = 0;
	EXPECT_ERROR(TEXSPACE_ERROR_OPTIONS_SIZE, "options->size is 0", texspace_frames_f32(out_f, out_s, NULL, 1, P9, 0, C9, 0, 3, &o));
	o.size = (uint32_t)sizeof(texspace_options) + 4;
	EXPECT_ERROR(TEXSPACE_ERROR_OPTIONS_SIZE, "options->size", texspace_lights_f64(out_d, out_s, P9d + 3, 1, 0, NULL, 1, P9d, 0, C9d, 0, 3, &o));

	/* the first layout (24 bytes, before flags) is still accepted, as flags 0 */
	{
		float a[9], b[9];
		texspace_options v1;
		texspace_options_default(&v1);
		v1.rule = TEXSPACE_RULE_GEOMETRIC;
		v1.flags = 0xffffffffu; /* not read: the caller's struct ends before it */
		v1.size = 24;
		texspace_options_default(&o);
		o.rule = TEXSPACE_RULE_GEOMETRIC;
		CHECK(texspace_frames_f32(a, NULL, NULL, 1, P9, 0, C9, 0, 3, &v1) == 0 && texspace_frames_f32(b, NULL, NULL, 1, P9, 0, C9, 0, 3, &o) == 0 &&
		        memcmp(a, b, sizeof a) == 0,
		    "a 24-byte options struct: %s", texspace_last_error());
	}
	/* flags: unknown bits refused; TEXSPACE_FLAG_SINGLE_PASS makes a non-finite vertex a status */
	texspace_options_default(&o);
	o.flags = 4;
	EXPECT_ERROR(TEXSPACE_ERROR_BAD_OPTION, "options->flags is 0x4", texspace_frames_f32(out_f, out_s, NULL, 1, P9, 0, C9, 0, 3, &o));
	o.flags = TEXSPACE_FLAG_SINGLE_PASS;
	fill();
	CHECK(texspace_frames_f32(out_f, out_s, NULL, 1, pn, 0, C9, 0, 3, &o) == TEXSPACE_OK && out_s[0] == TEXSPACE_STATUS_NON_FINITE &&
	        out_f[0] == 1 && out_f[4] == 1 && out_f[8] == 1 && out_f[1] == 0,
	    "single pass: a NaN vertex gives status %u and the identity", out_s[0]);
	{
		const uint32_t far[3] = {0, 1, 7};
		/* still an error naming the triangle (the outputs may be partly written: not checked) */
		int r = texspace_frames_f32(out_f, out_s, far, 1, P9, 0, C9, 0, 3, &o);
		CHECK(r == TEXSPACE_ERROR_INDEX_OUT_OF_RANGE && strstr(texspace_last_error(), "triangle 0") != NULL,
		    "single pass, index out of range: %d %s", r, texspace_last_error());
	}

	/* counts, strides and lights that do not fit together */
	EXPECT_ERROR(TEXSPACE_ERROR_BAD_ARGUMENT, "3 * triangle_count", texspace_frames_f32(out_f, out_s, NULL, 1, P9, 0, C9, 0, 2, NULL));
	EXPECT_ERROR(TEXSPACE_ERROR_BAD_ARGUMENT, "position_stride is 8", texspace_frames_f32(out_f, out_s, NULL, 1, P9, 8, C9, 0, 3, NULL));
	EXPECT_ERROR(TEXSPACE_ERROR_BAD_ARGUMENT, "uv_stride is 8", texspace_frames_f64(out_d, out_s, NULL, 1, P9d, 0, C9d, 8, 3, NULL));
	EXPECT_ERROR(TEXSPACE_ERROR_BAD_ARGUMENT, "light 1 is (0, 0, 0)", texspace_lights_f32(out_f, out_s, L, 2, 0, NULL, 1, P9, 0, C9, 0, 3, NULL));
	EXPECT_ERROR(TEXSPACE_ERROR_BAD_ARGUMENT, "exceed", texspace_frames_f32(out_f, out_s, ix, SIZE_MAX / 8, P9, 0, C9, 0, 3, NULL));
	EXPECT_ERROR(TEXSPACE_ERROR_BAD_ARGUMENT, "overflows", texspace_lights_f32(out_f, out_s, L, SIZE_MAX / 2, 1, ix, 3, P9, 0, C9, 0, 3, NULL));

	/* scratch memory for an interleaved buffer that cannot exist (2^44 vertices, 192 TiB);
	 * the library allocates before it reads a vertex, so nothing is read past P9 */
	EXPECT_ERROR(TEXSPACE_ERROR_OUT_OF_MEMORY, "could not allocate",
	    texspace_frames_f32(out_f, out_s, ix, 1, P9, 20, C9, 0, (size_t)1 << 44, NULL));

	for (i = 1; i <= 7; i++)
		CHECK(seen[i], "error code -%zu not exercised", i);
	/* TEXSPACE_ERROR_INTERNAL (-8) cannot be provoked through the ABI: the Rust unit test
	 * error::tests::a_panic_becomes_internal_error_with_its_message covers it. */

	/* success leaves the message; zero triangles need no pointers; NULL options are the defaults */
	before = texspace_last_error();
	CHECK(texspace_frames_f32(NULL, NULL, NULL, 0, NULL, 0, NULL, 0, 0, NULL) == TEXSPACE_OK, "empty mesh: %s", texspace_last_error());
	CHECK(texspace_lights_f64(NULL, NULL, NULL, 0, 0, NULL, 0, NULL, 0, NULL, 0, 0, NULL) == TEXSPACE_OK, "empty lights: %s", texspace_last_error());
	CHECK(texspace_affine_f64(NULL, NULL, 1, NULL, 0, NULL, 0, NULL, 0, 0, NULL) == TEXSPACE_OK, "empty affine: %s", texspace_last_error());
	CHECK(texspace_last_error() == before, "a successful call changed the last error");
	fill();
	CHECK(texspace_lights_f32(NULL, out_s, NULL, 0, 0, NULL, 1, P9, 0, C9, 0, 3, NULL) == TEXSPACE_OK && out_s[0] == 0 && out_s[1] == 0x5a,
	    "zero lights write only the status");
	{
		float a[9], b[9];
		texspace_options_default(&o);
		CHECK(texspace_frames_f32(a, NULL, NULL, 1, P9, 0, C9, 0, 3, NULL) == 0 && texspace_frames_f32(b, NULL, NULL, 1, P9, 0, C9, 0, 3, &o) == 0 &&
		        memcmp(a, b, sizeof a) == 0,
		    "options NULL is not texspace_options_default");
	}
	texspace_options_default(NULL);

	/* the message is per thread */
	EXPECT_ERROR(TEXSPACE_ERROR_NON_FINITE, "vertex 2", texspace_frames_f32(out_f, out_s, NULL, 1, pn, 0, C9, 0, 3, NULL));
	CHECK(pthread_create(&th, NULL, other_thread, NULL) == 0 && pthread_join(th, &thread_result) == 0 && thread_result == NULL,
	    "the other thread's error");
	CHECK(strstr(texspace_last_error(), "vertex 2") != NULL, "another thread's failure changed this thread's message: %s", texspace_last_error());

	/* names and version */
	CHECK(strcmp(texspace_version(), TEXSPACE_VERSION) == 0, "library %s, header %s", texspace_version(), TEXSPACE_VERSION);
	CHECK(strcmp(texspace_status_name(TEXSPACE_STATUS_DEGENERATE_UVS), "degenerate uvs") == 0, "status name");
	CHECK(strcmp(texspace_status_name(5), "invalid status") == 0, "status name of 5");
	printf("errors: codes -1 .. -7 each named, nothing written; thread-local messages\n");
}

int main(int argc, char** argv)
{
	if (argc != 2)
	{
		fprintf(stderr, "usage: %s VECTORS.bin\n", argv[0]);
		return 2;
	}
	printf("texspace %s\n", texspace_version());
	test_worked_example();
	test_errors();
	test_vectors(argv[1]);
	printf("%d checks, %d failures\n", checks, failures);
	return failures ? 1 : 0;
}
