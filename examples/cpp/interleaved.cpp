// Frames and light directions straight from an engine's interleaved vertex
// buffer: positions and texture coordinates are read in place through byte
// strides, with no copy into separate arrays on the caller's side.
//
//   c++ -std=c++17 interleaved.cpp $(pkg-config --cflags --libs texspace) -o interleaved
#include <texspace.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

namespace
{
// A typical 36-byte vertex: position, normal, texture coordinate, colour.
struct Vertex
{
	float position[3];
	float normal[3];
	float uv[2];
	std::uint32_t color;
};

void check(int code)
{
	if (code != TEXSPACE_OK)
		throw std::runtime_error(std::string("texspace: ") + texspace_last_error());
}

// A UV-mapped sphere: rows x columns quads, two triangles each; the seam
// column is duplicated so that u runs from 0 to 1.
void sphere(int rows, int columns, std::vector<Vertex>& vertices, std::vector<std::uint32_t>& indices)
{
	const float pi = 3.14159265358979f;
	for (int r = 0; r <= rows; r++)
		for (int c = 0; c <= columns; c++)
		{
			float u = float(c) / float(columns), v = float(r) / float(rows);
			float theta = 2 * pi * u, phi = pi * v;
			float n[3] = {std::sin(phi) * std::cos(theta), std::cos(phi), std::sin(phi) * std::sin(theta)};
			vertices.push_back({{n[0], n[1], n[2]}, {n[0], n[1], n[2]}, {u, v}, 0xffffffffu});
		}
	for (int r = 0; r < rows; r++)
		for (int c = 0; c < columns; c++)
		{
			std::uint32_t a = std::uint32_t(r * (columns + 1) + c), b = a + 1, d = a + std::uint32_t(columns + 1), e = d + 1;
			indices.insert(indices.end(), {a, b, d, b, e, d}); // outward normals, delta > 0
		}
}
} // namespace

int main()
{
	std::vector<Vertex> vertices;
	std::vector<std::uint32_t> indices;
	sphere(16, 32, vertices, indices);
	const std::size_t triangles = indices.size() / 3;

	texspace_options options;
	texspace_options_default(&options);
	options.rule = TEXSPACE_RULE_GEOMETRIC;

	// Both arrays live in the one buffer: base pointers at their members, stride sizeof(Vertex).
	std::vector<float> frames(9 * triangles);
	std::vector<std::uint8_t> status(triangles);
	check(texspace_frames_f32(frames.data(), status.data(), indices.data(), triangles, vertices[0].position,
	    sizeof(Vertex), vertices[0].uv, sizeof(Vertex), vertices.size(), &options));

	// A sun from above-front, in texture space per triangle (unit vectors).
	const float sun[3] = {0.3f, 0.9f, 0.3f};
	std::vector<float> directions(3 * triangles);
	check(texspace_lights_f32(directions.data(), nullptr, sun, 1, 0, indices.data(), triangles, vertices[0].position,
	    sizeof(Vertex), vertices[0].uv, sizeof(Vertex), vertices.size(), &options));

	std::size_t counts[9] = {};
	for (std::uint8_t s : status)
		counts[s < 9 ? s : 4]++;
	std::printf("%zu vertices (%zu bytes each), %zu triangles\n", vertices.size(), sizeof(Vertex), triangles);
	std::printf("status: %zu ok, %zu %s (the poles' collapsed triangles)\n", counts[0], counts[1],
	    texspace_status_name(TEXSPACE_STATUS_DEGENERATE_POSITIONS));
	std::size_t t = 16 * 32; // a triangle on the equator
	const float* m = &frames[9 * t];
	std::printf("triangle %zu: dp/ds = (%.4f, %.4f, %.4f), dp/dt = (%.4f, %.4f, %.4f), (b/a) n = (%.4f, %.4f, %.4f)\n", t,
	    m[0], m[1], m[2], m[3], m[4], m[5], m[6], m[7], m[8]);
	const float* l = &directions[3 * t];
	std::printf("triangle %zu: the sun in texture space (%.4f, %.4f, %.4f)\n", t, l[0], l[1], l[2]);
	return 0;
}
