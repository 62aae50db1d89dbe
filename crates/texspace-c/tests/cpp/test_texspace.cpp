// The header from C++17: it compiles warning-free under -pedantic, links
// without name mangling (extern "C"), and on a random mesh the results read
// from interleaved vertex structs are those from packed arrays bit for bit,
// for every function, rule, mode and thread count; SPEC section 9 by hand.
#include <texspace.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <random>
#include <type_traits>
#include <vector>

static_assert(std::is_standard_layout<texspace_options>::value, "texspace_options is a C struct");
static_assert(sizeof(texspace_options) == 7 * 4, "seven 32-bit fields");
static_assert(offsetof(texspace_options, threads) == 20, "threads last");

namespace
{
int failures = 0, checks = 0;

void expect(bool ok, const char* what, int a = 0, int b = 0)
{
	checks++;
	if (!ok)
	{
		failures++;
		std::fprintf(stderr, "FAIL: %s (%d, %d): %s\n", what, a, b, texspace_last_error());
	}
}

template <typename T>
struct Vertex
{
	T position[3];
	std::uint16_t bone; // something between the two, as engines have
	T uv[2];
	std::uint8_t flags;
};

template <typename T>
struct Calls;

template <>
struct Calls<float>
{
	static constexpr auto frames = texspace_frames_f32;
	static constexpr auto lights = texspace_lights_f32;
	static constexpr auto affine = texspace_affine_f32;
};

template <>
struct Calls<double>
{
	static constexpr auto frames = texspace_frames_f64;
	static constexpr auto lights = texspace_lights_f64;
	static constexpr auto affine = texspace_affine_f64;
};

template <typename T>
bool same(const std::vector<T>& a, const std::vector<T>& b)
{
	return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

template <typename T>
void interleaved_equals_packed(std::mt19937& rng)
{
	using C = Calls<T>;
	std::uniform_real_distribution<double> x(-2, 2);
	const std::size_t nv = 700, nt = 5000; // more than one 4096-triangle work chunk
	std::vector<Vertex<T>> v(nv);
	std::vector<T> p(3 * nv), c(2 * nv);
	for (std::size_t i = 0; i < nv; i++)
	{
		for (int k = 0; k < 3; k++)
			p[3 * i + k] = v[i].position[k] = T(x(rng));
		for (int k = 0; k < 2; k++)
			c[2 * i + k] = v[i].uv[k] = T(x(rng));
		v[i].bone = std::uint16_t(i);
		v[i].flags = 7;
	}
	std::vector<std::uint32_t> ix(3 * nt);
	for (auto& i : ix)
		i = std::uint32_t(rng() % nv);
	const T lights[9] = {T(0.2), T(1), T(0.5), T(-1), T(0.1), T(2), T(0), T(0), T(1)};
	const std::size_t vs = sizeof(Vertex<T>);
	for (int rule = TEXSPACE_RULE_ESTIMATE; rule <= TEXSPACE_RULE_FIXED; rule++)
		for (int mode = 0; mode < 2; mode++)
		{
			texspace_options o;
			texspace_options_default(&o);
			o.rule = texspace_rule(rule);
			o.mode = texspace_mode(mode);
			o.fixed_scale = 1.25f;
			std::vector<T> a(9 * nt), b(9 * nt), la(9 * nt), lb(9 * nt), aa(16 * nt), ab(16 * nt);
			std::vector<std::uint8_t> sa(nt), sb(nt);
			o.threads = 1;
			expect(C::frames(a.data(), sa.data(), ix.data(), nt, p.data(), 0, c.data(), 0, nv, &o) == 0, "packed frames", rule, mode);
			o.threads = std::uint32_t(rule % 3 == 0 ? 0 : 4);
			expect(C::frames(b.data(), sb.data(), ix.data(), nt, v[0].position, vs, v[0].uv, vs, nv, &o) == 0, "interleaved frames", rule, mode);
			expect(same(a, b) && same(sa, sb), "frames: interleaved == packed", rule, mode);
			int n = 1 + rule % 3, point = mode;
			expect(C::lights(la.data(), nullptr, lights, std::size_t(n), point, ix.data(), nt, p.data(), 0, c.data(), 0, nv, &o) == 0, "packed lights", rule, n);
			expect(C::lights(lb.data(), sb.data(), lights, std::size_t(n), point, ix.data(), nt, v[0].position, vs, v[0].uv, vs, nv, &o) == 0,
			    "interleaved lights", rule, n);
			la.resize(3 * std::size_t(n) * nt);
			lb.resize(3 * std::size_t(n) * nt);
			expect(same(la, lb) && same(sa, sb), "lights: interleaved == packed", rule, n);
			expect(C::affine(aa.data(), nullptr, mode, ix.data(), nt, p.data(), 0, c.data(), 0, nv, &o) == 0, "packed affine", rule, mode);
			expect(C::affine(ab.data(), nullptr, mode, ix.data(), nt, v[0].position, vs, v[0].uv, vs, nv, &o) == 0, "interleaved affine", rule, mode);
			expect(same(aa, ab), "affine: interleaved == packed", rule, mode);
			std::size_t ok = 0;
			for (auto s : sa)
				ok += s == 0;
			expect(ok > nt / 2, "most random triangles are fine", int(ok), int(nt));
		}
}
} // namespace

int main()
{
	std::mt19937 rng(20261215);
	interleaved_equals_packed<float>(rng);
	interleaved_equals_packed<double>(rng);

	// SPEC section 9: M = diag(2, 1, b/a), upper rule b/a = 2.
	const double p[9] = {0, 0, 0, 2, 0, 0, 0, 1, 0}, c[6] = {0, 0, 1, 0, 0, 1};
	double m[9];
	texspace_options o;
	texspace_options_default(&o);
	o.rule = TEXSPACE_RULE_UPPER;
	expect(texspace_frames_f64(m, nullptr, nullptr, 1, p, 0, c, 0, 3, &o) == TEXSPACE_OK, "SPEC 9");
	expect(m[0] == 2 && m[4] == 1 && m[8] == 2 && m[1] == 0 && m[3] == 0, "SPEC 9 M");
	expect(texspace_frames_f64(m, nullptr, nullptr, 1, p, 0, c, 0, 4, &o) == TEXSPACE_ERROR_BAD_ARGUMENT, "soup of 4 vertices");
	expect(std::strstr(texspace_last_error(), "3 * triangle_count") != nullptr, "message");

	std::printf("C++17: %d checks, %d failures\n", checks, failures);
	return failures ? 1 : 0;
}
