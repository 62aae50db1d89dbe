/*
 * The worked example of SPEC section 9 through the C interface: one triangle
 * whose texture is stretched 2x along x, its frame M under every b/a rule,
 * and a light carried into texture space.
 *
 *   cc -std=c99 frames.c $(pkg-config --cflags --libs texspace) -o frames
 */
#include <stdio.h>
#include <texspace.h>

/* x + 0 turns -0 (which the normal's components can be) into 0 for printing */
static double z(float x)
{
	return (double)x + 0.0;
}

int main(void)
{
	/* p = (0,0,0), (2,0,0), (0,1,0); c = (0,0), (1,0), (0,1) */
	const float positions[9] = {0, 0, 0, 2, 0, 0, 0, 1, 0};
	const float uvs[6] = {0, 0, 1, 0, 0, 1};
	const char* names[8] = {"estimate", "isotropic", "lower", "upper", "arithmetic", "geometric", "harmonic", "fixed 0.75"};
	const float light[3] = {1, 1, 0};
	float m[9], dir[3];
	uint8_t status;
	texspace_options options;
	int rule;

	printf("texspace %s: SPEC section 9, M = [[2,0,0],[0,1,0],[0,0,b/a]]\n", texspace_version());
	for (rule = TEXSPACE_RULE_ESTIMATE; rule <= TEXSPACE_RULE_FIXED; rule++)
	{
		texspace_options_default(&options);
		options.rule = (texspace_rule)rule;
		options.fixed_scale = 0.75f;
		/* no indices: the three vertices are one triangle; strides 0: packed arrays */
		if (texspace_frames_f32(m, &status, NULL, 1, positions, 0, uvs, 0, 3, &options) != TEXSPACE_OK)
		{
			fprintf(stderr, "%s\n", texspace_last_error());
			return 1;
		}
		printf("%-10s  M = [[%g, %g, %g], [%g, %g, %g], [%g, %g, %.6f]]  %s\n", names[rule], z(m[0]), z(m[1]), z(m[2]), z(m[3]),
		    z(m[4]), z(m[5]), z(m[6]), z(m[7]), z(m[8]), texspace_status_name(status));
	}
	/* L = (1, 1, 0) -> M L = (2, 1, 0) -> (2, 1, 0) / sqrt(5) under any rule */
	if (texspace_lights_f32(dir, NULL, light, 1, 0, NULL, 1, positions, 0, uvs, 0, 3, NULL) != TEXSPACE_OK)
	{
		fprintf(stderr, "%s\n", texspace_last_error());
		return 1;
	}
	printf("light (1, 1, 0) in texture space: (%.6f, %.6f, %.6f)\n", z(dir[0]), z(dir[1]), z(dir[2]));
	return 0;
}
