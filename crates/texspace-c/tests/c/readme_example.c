/* The README's "From C and C++" example, compiled and run by tests.d/c.sh:
 * readme_snippet.h is the example's code block (less its #include), cut out
 * of README.md by the script, here run on the SPEC section 9 triangle held in
 * an interleaved vertex buffer. */
#include <stdio.h>
#include <texspace.h>

typedef struct
{
	float position[3];
	float normal[3];
	float uv[2];
} Vertex;

int main(void)
{
	const Vertex vertices[3] = {{{0, 0, 0}, {0, 0, 1}, {0, 0}}, {{2, 0, 0}, {0, 0, 1}, {1, 0}}, {{0, 1, 0}, {0, 0, 1}, {0, 1}}};
	const uint32_t indices[3] = {0, 1, 2};
	const size_t triangle_count = 1, vertex_count = 3;
	float frames[9] = {0};
	uint8_t status[1] = {99};
#include "readme_snippet.h"
	/* SPEC section 9: M = diag(2, 1, sqrt 2) under the geometric rule */
	if (!(frames[0] == 2 && frames[4] == 1 && frames[8] > 1.414f && frames[8] < 1.4143f && status[0] == 0))
	{
		fprintf(stderr, "the README example computed %g %g %g, status %u\n", frames[0], frames[4], frames[8], status[0]);
		return 1;
	}
	printf("README example: M = diag(%g, %g, %g)\n", frames[0], frames[4], frames[8]);
	return 0;
}
