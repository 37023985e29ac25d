// Renderer: coverage against the analytic projected sphere, the shading
// formula on lit planes (see render/renderer.h), texture lookup, AOVs,
// thread-count determinism and option/input validation.
#include "render/renderer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "decoder/error.h"
#include "tests/render/test_scenes.h"

namespace ae {
namespace {

using test::PixelIndex;

Image RenderOnce(const Avatar& avatar, const RenderOptions& options) {
  Renderer renderer(avatar, options);
  Image image;
  renderer.Render(test::RestFrame(avatar), &image);
  return image;
}

// Unlit white: rgb = 1 where a sample hits, so the mean is the coverage.
RenderOptions CoverageOptions(int spp) {
  RenderOptions o;
  o.spp = spp;
  o.ambient = 1.0f;
  o.specular = 0.0f;
  return o;
}

// Area in px^2 of the perspective image of a sphere (radius r, centre at
// distance `dist` from the eye, `theta` off the optical axis), focal length f
// px: the cone of half-angle a = asin(r / dist) cut by the image plane is an
// ellipse of area pi f^2 sin^2 a cos a / (cos^2 theta - sin^2 a)^(3/2).
double ProjectedSphereArea(double r, double dist, double theta, double f) {
  const double sa = r / dist, ca = std::sqrt(1.0 - sa * sa), ct = std::cos(theta);
  return M_PI * f * f * sa * sa * ca / std::pow(ct * ct - sa * sa, 1.5);
}

void ExpectCoverage(const glm::vec3& centre) {
  Avatar avatar;
  test::AddSphere(&avatar, centre, 1.0f, 256, 200);
  ASSERT_GE(avatar.triangle_count(), 100000);
  const glm::vec3 eye(0.0f, 0.0f, 6.0f);
  avatar.camera = test::LookAt(eye, {0.0f, 0.0f, 0.0f}, 0.6f, 960, 640);
  const glm::vec3 to_centre = centre - eye;
  const double dist = glm::length(to_centre);
  const double theta = std::acos(-to_centre.z / dist);
  const double f = 320.0 / std::tan(0.3);
  const double expected = ProjectedSphereArea(1.0, dist, theta, f);

  const Image one = RenderOnce(avatar, CoverageOptions(1));
  size_t hits = 0;
  for (uint32_t id : one.prim_id) hits += id != kNoHit;
  EXPECT_NEAR(hits / expected, 1.0, 0.005) << "1 spp: " << hits << " px vs " << expected;

  const Image sixteen = RenderOnce(avatar, CoverageOptions(16));
  double covered = 0;
  for (size_t p = 0; p < sixteen.pixel_count(); ++p) covered += sixteen.rgb[3 * p];
  EXPECT_NEAR(covered / expected, 1.0, 0.005) << "16 spp: " << covered << " px vs " << expected;
}

TEST(RendererTest, SphereCoverageMatchesProjectedAreaOnAxis) { ExpectCoverage({0, 0, 0}); }

TEST(RendererTest, SphereCoverageMatchesProjectedEllipseOffAxis) {
  ExpectCoverage({1.3f, 0.6f, -0.5f});
}

// A plane z = 0 facing +Z seen obliquely; every lit pixel is checked against
// the documented formula, evaluated in double from the pixel's camera ray.
struct PlaneScene {
  Avatar avatar;
  RenderOptions options;
  PlaneScene() {
    test::AddQuad(&avatar, -3, -3, 3, 3, 0.0f);
    avatar.materials[0].base_color_factor = glm::vec4(0.8f, 0.6f, 0.4f, 1.0f);
    avatar.materials[0].roughness = 0.5f;
    avatar.camera = test::LookAt({0.4f, 0.3f, 3.0f}, {0.0f, 0.0f, 0.0f}, 0.7f, 96, 64);
    options.width = 96;
    options.height = 64;
    options.ambient = 0.2f;
    options.specular = 0.0f;
  }
};

// Expected rgb for the plane scene at pixel centre (x, y) (dir = the camera ray).
glm::dvec3 ExpectedPlane(const PlaneScene& s, const CameraModel& cam, int x, int y) {
  glm::vec3 o, d;
  cam.Ray(x + 0.5f, y + 0.5f, &o, &d);
  const glm::dvec3 od(o), dd(d);
  const glm::dvec3 p = od + (-od.z / dd.z) * dd;
  const glm::dvec3 n(0, 0, 1), v = -dd;
  const glm::dvec3 base(glm::vec3(s.avatar.materials[0].base_color_factor));
  const double rough = s.avatar.materials[0].roughness;
  const double alpha = std::max(rough * rough, 0.01);
  const double shininess = 2.0 / (alpha * alpha) - 2.0;
  glm::dvec3 diffuse(0.0), spec(0.0);
  for (const Light& light : s.avatar.lights) {
    glm::dvec3 l;
    double atten = 1.0;
    if (light.type == Light::Type::kDirectional) {
      l = -glm::normalize(glm::dvec3(light.direction));
    } else {
      const glm::dvec3 to = glm::dvec3(light.position) - p;
      const double dist = glm::length(to);
      l = to / dist;
      atten = 1.0 / (dist * dist);
      if (light.range > 0) atten *= std::clamp(1.0 - std::pow(dist / light.range, 4.0), 0.0, 1.0);
      if (light.type == Light::Type::kSpot) {
        const double cd = glm::dot(-l, glm::normalize(glm::dvec3(light.direction)));
        const double co = std::cos(light.outer_cone), ci = std::cos(light.inner_cone);
        const double a = std::clamp((cd - co) / std::max(1e-3, ci - co), 0.0, 1.0);
        atten *= a * a;
      }
    }
    const glm::dvec3 e = glm::dvec3(light.color) * (light.intensity * atten);
    const double ndotl = std::max(0.0, glm::dot(n, l));
    diffuse += e * ndotl;
    const glm::dvec3 h = glm::normalize(l + v);
    spec += e * (ndotl * std::pow(std::max(0.0, glm::dot(n, h)), shininess));
  }
  return base * (double(s.options.ambient) + diffuse) + double(s.options.specular) * spec;
}

void ExpectPlaneMatchesFormula(const PlaneScene& s) {
  Renderer renderer(s.avatar, s.options);
  Image image;
  renderer.Render(test::RestFrame(s.avatar), &image);
  int checked = 0;
  for (int y = 0; y < image.height; ++y) {
    for (int x = 0; x < image.width; ++x) {
      const size_t p = PixelIndex(image.width, x, y);
      ASSERT_NE(image.prim_id[p], kNoHit) << x << "," << y;
      const glm::dvec3 want = ExpectedPlane(s, renderer.camera(), x, y);
      for (int c = 0; c < 3; ++c)
        ASSERT_NEAR(image.rgb[3 * p + c], want[c], 2e-5 + 2e-5 * want[c])
            << "pixel " << x << "," << y << " channel " << c;
      ++checked;
    }
  }
  EXPECT_EQ(checked, 96 * 64);
}

TEST(RendererTest, DirectionalLambertPlusAmbient) {
  PlaneScene s;
  Light l;
  l.type = Light::Type::kDirectional;
  l.direction = glm::normalize(glm::vec3(0.3f, -0.5f, -1.0f));
  l.color = {1.0f, 0.9f, 0.8f};
  l.intensity = 1.5f;
  s.avatar.lights.push_back(l);
  ExpectPlaneMatchesFormula(s);
  // One exact value: the spec says a white surface facing an intensity-1
  // light reaches 1 + ambient, here base * (0.2 + 1.5 * colour * N.L).
  Renderer r(s.avatar, s.options);
  Image image;
  r.Render(test::RestFrame(s.avatar), &image);
  const float ndotl = -l.direction.z;
  EXPECT_NEAR(image.rgb[0], 0.8f * (0.2f + 1.5f * ndotl), 1e-5f);
}

TEST(RendererTest, PointAndSpotLightsWithRangeAndCone) {
  PlaneScene s;
  Light point;
  point.type = Light::Type::kPoint;
  point.position = {0.5f, 0.4f, 1.0f};
  point.range = 2.5f;
  point.intensity = 2.0f;
  point.color = {0.9f, 1.0f, 0.7f};
  Light spot;
  spot.type = Light::Type::kSpot;
  spot.position = {-0.5f, -0.2f, 1.5f};
  spot.direction = glm::normalize(glm::vec3(0.1f, 0.0f, -1.0f));
  spot.inner_cone = 0.2f;
  spot.outer_cone = 0.5f;
  spot.intensity = 3.0f;
  s.avatar.lights = {point, spot};
  ExpectPlaneMatchesFormula(s);
}

TEST(RendererTest, BlinnPhongSpecular) {
  PlaneScene s;
  s.options.specular = 0.5f;
  s.avatar.materials[0].roughness = 0.4f;
  Light l;
  l.direction = glm::normalize(glm::vec3(-0.2f, -0.1f, -1.0f));
  l.intensity = 1.0f;
  Light p;
  p.type = Light::Type::kPoint;
  p.position = {0.2f, 0.2f, 1.0f};
  s.avatar.lights = {l, p};
  ExpectPlaneMatchesFormula(s);
}

TEST(RendererTest, ShadowRaysDarkenOccludedPoints) {
  Avatar avatar;
  test::AddQuad(&avatar, -3, -3, 3, 3, 0.0f);                  // receiver
  test::AddQuad(&avatar, -0.25f, -0.25f, 0.25f, 0.25f, 0.5f);  // occluder
  avatar.camera = test::LookAt({0, 0, 3}, {0, 0, 0}, 0.9f, 120, 80);
  Light l;
  l.direction = glm::normalize(glm::vec3(1, 0, -1));  // shadow at x in [0.25, 0.75]
  avatar.lights.push_back(l);
  RenderOptions o;
  o.width = 120;
  o.height = 80;
  o.specular = 0.0f;
  const float lit = 0.25f + std::sqrt(0.5f);
  for (bool shadows : {false, true}) {
    o.shadows = shadows;
    Renderer r(avatar, o);
    Image image;
    r.Render(test::RestFrame(avatar), &image);
    glm::vec2 shadowed, open;
    ASSERT_TRUE(r.camera().Project({0.5f, 0.0f, 0.0f}, &shadowed));
    ASSERT_TRUE(r.camera().Project({-0.8f, 0.0f, 0.0f}, &open));
    const size_t ps = PixelIndex(120, int(shadowed.x), int(shadowed.y));
    const size_t po = PixelIndex(120, int(open.x), int(open.y));
    EXPECT_EQ(image.prim_id[ps] / 2, 0u);  // the receiver, not the occluder
    EXPECT_NEAR(image.rgb[3 * ps], shadows ? 0.25f : lit, 1e-5f);
    EXPECT_NEAR(image.rgb[3 * po], lit, 1e-5f);
  }
}

TEST(RendererTest, MissedRaysGetTheBackground) {
  Avatar avatar;
  test::AddQuad(&avatar, -0.1f, -0.1f, 0.1f, 0.1f, 0.0f);
  avatar.camera = test::LookAt({0, 0, 3}, {0, 0, 0}, 0.5f, 40, 40);
  RenderOptions o;
  o.width = o.height = 40;
  o.background[0] = 0.1f;
  o.background[1] = 0.2f;
  o.background[2] = 0.3f;
  const Image image = RenderOnce(avatar, o);
  EXPECT_EQ(image.rgb[0], 0.1f);
  EXPECT_EQ(image.rgb[1], 0.2f);
  EXPECT_EQ(image.rgb[2], 0.3f);
  EXPECT_EQ(image.depth[0], std::numeric_limits<float>::infinity());
  EXPECT_EQ(image.object_id[0], kNoHit);
  EXPECT_EQ(image.prim_id[0], kNoHit);
  EXPECT_EQ(image.normal[0], 0.0f);
  const size_t centre = PixelIndex(40, 20, 20);
  EXPECT_NE(image.prim_id[centre], kNoHit);
}

// Two quads, nodes 3 and 7: ids, barycentrics, depth and normal AOVs.
TEST(RendererTest, AovsOnTwoObjectScene) {
  Avatar avatar;
  test::AddQuad(&avatar, -1.0f, -0.5f, -0.05f, 0.5f, 0.0f, /*object=*/3, /*material=*/0);
  test::AddQuad(&avatar, 0.05f, -0.5f, 1.0f, 0.5f, -0.2f, /*object=*/7, /*material=*/1);
  avatar.camera = test::LookAt({0, 0, 2}, {0, 0, 0}, 0.8f, 160, 96);
  RenderOptions o;
  o.width = 160;
  o.height = 96;
  Renderer r(avatar, o);
  const Frame frame = test::RestFrame(avatar);
  Image image;
  r.Render(frame, &image);
  int left = 0, right = 0;
  for (int y = 0; y < o.height; ++y) {
    for (int x = 0; x < o.width; ++x) {
      const size_t p = PixelIndex(o.width, x, y);
      const uint32_t prim = image.prim_id[p];
      if (prim == kNoHit) {
        EXPECT_EQ(image.object_id[p], kNoHit);
        continue;
      }
      ASSERT_LT(prim, 4u);
      EXPECT_EQ(image.object_id[p], prim < 2 ? 3u : 7u);
      (prim < 2 ? left : right)++;
      // The barycentric point on prim_id projects back to the pixel centre.
      const float u = image.barycentric[2 * p], v = image.barycentric[2 * p + 1];
      ASSERT_GE(u, 0.0f);
      ASSERT_GE(v, 0.0f);
      ASSERT_LE(u + v, 1.0f + 1e-6f);
      const uint32_t* tri = &avatar.indices[3 * prim];
      const glm::vec3 hit = (1 - u - v) * frame.positions[tri[0]] + u * frame.positions[tri[1]] +
                            v * frame.positions[tri[2]];
      glm::vec2 px;
      float depth;
      ASSERT_TRUE(r.camera().Project(hit, &px, &depth));
      EXPECT_NEAR(px.x, x + 0.5f, 1e-3f);
      EXPECT_NEAR(px.y, y + 0.5f, 1e-3f);
      EXPECT_NEAR(image.depth[p], depth, 1e-5f);
      EXPECT_NEAR(image.depth[p], prim < 2 ? 2.0f : 2.2f, 1e-5f);
      EXPECT_EQ(image.normal[3 * p + 2], 1.0f);
    }
  }
  EXPECT_GT(left, 1000);
  EXPECT_GT(right, 1000);
  // Pixels left of / right of the gap belong to the expected node.
  EXPECT_EQ(image.object_id[PixelIndex(o.width, 40, 48)], 3u);
  EXPECT_EQ(image.object_id[PixelIndex(o.width, 120, 48)], 7u);
  EXPECT_EQ(image.object_id[PixelIndex(o.width, 80, 48)], kNoHit);
}

TEST(RendererTest, NormalAovFacesTheCamera) {
  Avatar avatar;
  test::AddQuad(&avatar, -1, -1, 1, 1, 0.0f);
  for (glm::vec3& n : avatar.normals) n = -n;  // authored facing away
  avatar.camera = test::LookAt({0, 0, 2}, {0, 0, 0}, 0.5f, 32, 32);
  RenderOptions o;
  o.width = o.height = 32;
  const Image image = RenderOnce(avatar, o);
  EXPECT_EQ(image.normal[3 * PixelIndex(32, 16, 16) + 2], 1.0f);
}

// A quad exactly filling a square image (yfov = 2 atan(1/2) at distance 1),
// so pixel centre (x, y) has uv = (u0 + (u1 - u0)(x + .5) / W, same for v).
struct TextureScene {
  static constexpr int kSize = 24;  // 3 px per texel of an 8x8 texture
  Avatar avatar;
  RenderOptions options;
  explicit TextureScene(float u0 = 0, float v0 = 0, float u1 = 1, float v1 = 1, int channels = 3) {
    test::AddQuad(&avatar, -0.5f, -0.5f, 0.5f, 0.5f, 0.0f, 0, 0, u0, v0, u1, v1);
    avatar.camera = test::LookAt({0, 0, 1}, {0, 0, 0}, 2.0f * std::atan(0.5f), kSize, kSize);
    Texture t;
    t.width = t.height = 8;
    t.channels = channels;
    t.data.resize(8 * 8 * channels);
    for (int y = 0; y < 8; ++y)
      for (int x = 0; x < 8; ++x) {
        float* c = &t.data[(y * 8 + x) * channels];
        c[0] = x / 8.0f;
        c[1] = y / 8.0f;
        c[2] = (x + y) % 2 ? 1.0f : 0.0f;  // checker
        if (channels == 4) c[3] = 0.5f;
      }
    avatar.textures.push_back(t);
    avatar.materials[0].base_color_texture = 0;
    avatar.materials[0].base_color_factor = glm::vec4(1.0f, 0.5f, 1.0f, 1.0f);
    options.width = options.height = kSize;
    options.ambient = 1.0f;  // no lights: rgb = factor * texel
    options.specular = 0.0f;
  }
};

// Bilinear REPEAT lookup at texture coordinate (u, v), in double.
glm::dvec3 Bilinear(const Texture& t, double u, double v) {
  const double x = (u - std::floor(u)) * t.width - 0.5, y = (v - std::floor(v)) * t.height - 0.5;
  const double fx = x - std::floor(x), fy = y - std::floor(y);
  auto texel = [&](int i, int j) {
    i = ((i % t.width) + t.width) % t.width;
    j = ((j % t.height) + t.height) % t.height;
    const float* c = &t.data[(j * t.width + i) * t.channels];
    return glm::dvec3(c[0], c[1], c[2]);
  };
  const int i = int(std::floor(x)), j = int(std::floor(y));
  return (1 - fx) * (1 - fy) * texel(i, j) + fx * (1 - fy) * texel(i + 1, j) +
         (1 - fx) * fy * texel(i, j + 1) + fx * fy * texel(i + 1, j + 1);
}

void ExpectTextureLookup(const TextureScene& s, double u0, double v0, double u1, double v1,
                         const Texture& texture) {
  const Image image = RenderOnce(s.avatar, s.options);
  const int n = TextureScene::kSize;
  const glm::dvec3 factor(1.0, 0.5, 1.0);
  for (int y = 0; y < n; ++y) {
    for (int x = 0; x < n; ++x) {
      const double u = u0 + (u1 - u0) * (x + 0.5) / n, v = v0 + (v1 - v0) * (y + 0.5) / n;
      const glm::dvec3 want = factor * Bilinear(texture, u, v);
      const size_t p = PixelIndex(n, x, y);
      for (int c = 0; c < 3; ++c)
        ASSERT_NEAR(image.rgb[3 * p + c], want[c], 1e-4) << x << "," << y << " c" << c;
    }
  }
}

TEST(RendererTest, TexelCentresShowTheTexelTopLeftOrigin) {
  const TextureScene s;
  const Image image = RenderOnce(s.avatar, s.options);
  // Pixel (3i + 1, 3j + 1) is the centre of texel (i, j); row 0 at the top.
  for (int j = 0; j < 8; ++j) {
    for (int i = 0; i < 8; ++i) {
      const size_t p = PixelIndex(TextureScene::kSize, 3 * i + 1, 3 * j + 1);
      EXPECT_NEAR(image.rgb[3 * p + 0], i / 8.0f, 1e-5f);
      EXPECT_NEAR(image.rgb[3 * p + 1], 0.5f * j / 8.0f, 1e-5f);
      EXPECT_NEAR(image.rgb[3 * p + 2], (i + j) % 2 ? 1.0f : 0.0f, 1e-5f);
    }
  }
}

TEST(RendererTest, BilinearLookupBetweenTexels) {
  const TextureScene s;
  ExpectTextureLookup(s, 0, 0, 1, 1, s.avatar.textures[0]);
}

TEST(RendererTest, RepeatWrapIncludingNegativeUv) {
  const TextureScene s(-1.0f, -0.5f, 1.0f, 1.5f);
  ExpectTextureLookup(s, -1.0, -0.5, 1.0, 1.5, s.avatar.textures[0]);
}

TEST(RendererTest, FourChannelTextureIgnoresAlpha) {
  const TextureScene s(0, 0, 1, 1, 4);
  ExpectTextureLookup(s, 0, 0, 1, 1, s.avatar.textures[0]);
}

TEST(RendererTest, FrameTextureOverridesTheAvatarTexture) {
  const TextureScene s;
  Texture other = test::Checker(8, 2, {0.1f, 0.2f, 0.3f}, {0.9f, 0.8f, 0.7f});
  Frame frame = test::RestFrame(s.avatar);
  frame.textures = {other};
  Renderer r(s.avatar, s.options);
  Image image;
  r.Render(frame, &image);
  const size_t p = PixelIndex(TextureScene::kSize, 1, 1);  // texel (0, 0): colour a
  EXPECT_NEAR(image.rgb[3 * p + 0], 0.1f, 1e-5f);
  EXPECT_NEAR(image.rgb[3 * p + 1], 0.5f * 0.2f, 1e-5f);
  EXPECT_NEAR(image.rgb[3 * p + 2], 0.3f, 1e-5f);
  // An empty frame texture falls back to the avatar's (FrameTexture).
  frame.textures = {Texture()};
  r.Render(frame, &image);
  EXPECT_NEAR(image.rgb[3 * PixelIndex(TextureScene::kSize, 4, 1)], 1.0f / 8.0f, 1e-5f);
}

// A textured, lit sphere over a plane, with shadows: exercises every path.
Avatar DeterminismScene() {
  Avatar avatar;
  test::AddSphere(&avatar, {0, 0, 0}, 1.0f, 96, 64, 1, 0);
  test::AddQuad(&avatar, -3, -3, 3, 3, -1.2f, 2, 1);
  avatar.textures.push_back(test::Checker(64, 8, {0.9f, 0.2f, 0.1f}, {0.1f, 0.8f, 0.9f}));
  avatar.materials[0].base_color_texture = 0;
  avatar.materials[0].roughness = 0.3f;
  avatar.materials[1].metallic = 0.5f;
  Light key;
  key.direction = glm::normalize(glm::vec3(-0.5f, -0.4f, -1.0f));
  Light fill;
  fill.type = Light::Type::kSpot;
  fill.position = {1.5f, 1.0f, 2.5f};
  fill.direction = glm::normalize(-fill.position);
  fill.intensity = 4.0f;
  avatar.lights = {key, fill};
  avatar.camera = test::LookAt({0.5f, 0.8f, 4.0f}, {0, 0, 0}, 0.7f, 201, 133);
  return avatar;
}

void ExpectSameImage(const Image& a, const Image& b) {
  ASSERT_EQ(a.width, b.width);
  ASSERT_EQ(a.height, b.height);
  auto same = [](const auto& x, const auto& y) {
    return x.size() == y.size() && std::memcmp(x.data(), y.data(), x.size() * sizeof(x[0])) == 0;
  };
  EXPECT_TRUE(same(a.rgb, b.rgb));
  EXPECT_TRUE(same(a.depth, b.depth));
  EXPECT_TRUE(same(a.normal, b.normal));
  EXPECT_TRUE(same(a.object_id, b.object_id));
  EXPECT_TRUE(same(a.prim_id, b.prim_id));
  EXPECT_TRUE(same(a.barycentric, b.barycentric));
}

class DeterminismTest : public ::testing::TestWithParam<int> {};

TEST_P(DeterminismTest, OneAndTwoThreadsAreBitIdentical) {
  const Avatar avatar = DeterminismScene();
  RenderOptions o;
  o.width = 201;  // not a multiple of the 4x4 blocks or 32 px tiles
  o.height = 133;
  o.spp = GetParam();
  o.shadows = true;
  o.threads = 1;
  const Image one = RenderOnce(avatar, o);
  o.threads = 2;
  const Image two = RenderOnce(avatar, o);
  ExpectSameImage(one, two);
  // Something was actually rendered: both objects and the background.
  size_t sphere = 0, plane = 0;
  for (uint32_t id : one.object_id) {
    sphere += id == 1;
    plane += id == 2;
  }
  EXPECT_GT(sphere, 2000u);
  EXPECT_GT(plane, 2000u);
  // Rendering again with the same renderer gives the same image.
  Renderer r(avatar, o);
  Image again;
  r.Render(test::RestFrame(avatar), &again);
  r.Render(test::RestFrame(avatar), &again);
  ExpectSameImage(two, again);
}

INSTANTIATE_TEST_SUITE_P(Spp, DeterminismTest, ::testing::Values(1, 4, 16));

TEST(RendererTest, HigherSppOnlyChangesEdgePixels) {
  const Avatar avatar = DeterminismScene();
  RenderOptions o;
  o.width = 201;
  o.height = 133;
  const Image one = RenderOnce(avatar, o);
  o.spp = 16;
  const Image sixteen = RenderOnce(avatar, o);
  // Interior pixels (all 3x3 neighbours on the same triangle) agree closely;
  // the AOV sample of 16 spp is not the centre but lies within the pixel.
  size_t compared = 0;
  for (int y = 1; y + 1 < o.height; ++y)
    for (int x = 1; x + 1 < o.width; ++x) {
      const size_t p = PixelIndex(o.width, x, y);
      bool interior = one.object_id[p] == 2;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
          interior = interior && one.object_id[PixelIndex(o.width, x + dx, y + dy)] == 2 &&
                     sixteen.object_id[PixelIndex(o.width, x + dx, y + dy)] == 2;
      if (!interior) continue;
      ++compared;
      EXPECT_NEAR(one.rgb[3 * p], sixteen.rgb[3 * p], 0.02f) << x << "," << y;
    }
  EXPECT_GT(compared, 1000u);
}

TEST(SamplePatternTest, StratifiedFixedAndAovSampleNearestCentre) {
  EXPECT_EQ(SamplePattern(1), std::vector<glm::vec2>{glm::vec2(0.5f, 0.5f)});
  EXPECT_EQ(AovSampleIndex(1), 0);
  for (int spp : {4, 16}) {
    const std::vector<glm::vec2> p = SamplePattern(spp);
    ASSERT_EQ(static_cast<int>(p.size()), spp);
    const int n = spp == 4 ? 2 : 4;
    std::vector<int> cells(spp, 0);
    for (const glm::vec2& o : p) {
      ASSERT_GE(o.x, 0.0f);
      ASSERT_LT(o.x, 1.0f);
      ASSERT_GE(o.y, 0.0f);
      ASSERT_LT(o.y, 1.0f);
      ++cells[int(o.y * n) * n + int(o.x * n)];
    }
    for (int c : cells) EXPECT_EQ(c, 1) << "one sample per stratum, spp " << spp;
    const int a = AovSampleIndex(spp);
    for (const glm::vec2& o : p)
      EXPECT_LE(glm::length(p[a] - glm::vec2(0.5f)), glm::length(o - glm::vec2(0.5f)));
    EXPECT_EQ(SamplePattern(spp), p);  // fixed
  }
  EXPECT_THROW(SamplePattern(8), Error);
}

// The AOVs of a multi-sample render come from the AOV sample: its barycentric
// hit point projects to pixel + SamplePattern(spp)[AovSampleIndex(spp)].
TEST(RendererTest, AovsComeFromTheSampleNearestTheCentre) {
  Avatar avatar;
  test::AddQuad(&avatar, -1, -1, 1, 1, 0.0f);
  avatar.camera = test::LookAt({0.2f, 0.1f, 2}, {0, 0, 0}, 0.5f, 40, 24);
  for (int spp : {4, 16}) {
    RenderOptions o;
    o.width = 40;
    o.height = 24;
    o.spp = spp;
    Renderer r(avatar, o);
    const Frame frame = test::RestFrame(avatar);
    Image image;
    r.Render(frame, &image);
    const glm::vec2 off = SamplePattern(spp)[AovSampleIndex(spp)];
    for (int y = 0; y < o.height; ++y)
      for (int x = 0; x < o.width; ++x) {
        const size_t p = PixelIndex(o.width, x, y);
        ASSERT_NE(image.prim_id[p], kNoHit);
        const float u = image.barycentric[2 * p], v = image.barycentric[2 * p + 1];
        const uint32_t* tri = &avatar.indices[3 * image.prim_id[p]];
        const glm::vec3 hit = (1 - u - v) * frame.positions[tri[0]] + u * frame.positions[tri[1]] +
                              v * frame.positions[tri[2]];
        glm::vec2 px;
        ASSERT_TRUE(r.camera().Project(hit, &px));
        ASSERT_NEAR(px.x, x + off.x, 1e-3f) << spp << " spp, pixel " << x << "," << y;
        ASSERT_NEAR(px.y, y + off.y, 1e-3f) << spp << " spp, pixel " << x << "," << y;
      }
  }
}

TEST(RendererTest, FrameDeformationMovesTheSurface) {
  Avatar avatar;
  test::AddQuad(&avatar, -1, -1, 1, 1, 0.0f);
  avatar.camera = test::LookAt({0, 0, 2}, {0, 0, 0}, 0.5f, 32, 32);
  RenderOptions o;
  o.width = o.height = 32;
  Renderer r(avatar, o);
  Frame frame = test::RestFrame(avatar);
  Image image;
  r.Render(frame, &image);
  EXPECT_NEAR(image.depth[PixelIndex(32, 16, 16)], 2.0f, 1e-5f);
  for (glm::vec3& p : frame.positions) p.z += 0.5f;  // refit, not rebuild
  r.Render(frame, &image);
  EXPECT_NEAR(image.depth[PixelIndex(32, 16, 16)], 1.5f, 1e-5f);
  EXPECT_GE(r.last_timings().bvh_update_ms, 0.0);
  EXPECT_GT(r.last_timings().trace_shade_ms, 0.0);
}

TEST(RendererTest, AovsOffLeavesThemEmpty) {
  Avatar avatar;
  test::AddQuad(&avatar, -1, -1, 1, 1, 0.0f);
  avatar.camera = test::LookAt({0, 0, 2}, {0, 0, 0}, 0.5f, 32, 32);
  RenderOptions o;
  o.width = o.height = 32;
  Image image = RenderOnce(avatar, o);
  EXPECT_EQ(image.prim_id.size(), 32u * 32u);
  const std::vector<float> rgb_with_aovs = image.rgb;
  o.aovs = false;
  Renderer r(avatar, o);
  r.Render(test::RestFrame(avatar), &image);
  EXPECT_EQ(image.rgb.size(), 3u * 32u * 32u);
  // Jobs switch AOVs off when they only need colour: the colour must not change.
  EXPECT_TRUE(image.rgb == rgb_with_aovs);
  EXPECT_TRUE(image.depth.empty());
  EXPECT_TRUE(image.normal.empty());
  EXPECT_TRUE(image.object_id.empty());
  EXPECT_TRUE(image.prim_id.empty());
  EXPECT_TRUE(image.barycentric.empty());
}

TEST(RendererTest, NoCameraUsesTheDefaultCamera) {
  Avatar avatar;
  test::AddSphere(&avatar, {0, 1.6f, 0}, 0.1f, 32, 16);
  RenderOptions o;
  o.width = 96;
  o.height = 64;
  Renderer r(avatar, o);
  const Camera expected = DefaultCamera(avatar, 96, 64);
  EXPECT_EQ(r.camera().position(), glm::vec3(expected.camera_to_world[3]));
  Image image;
  r.Render(test::RestFrame(avatar), &image);
  EXPECT_NE(image.prim_id[PixelIndex(96, 48, 32)], kNoHit);
}

TEST(RenderOptionsTest, ValidateNamesFieldAndValue) {
  RenderOptions o;
  EXPECT_EQ(o.Validate(), "");
  o.spp = 3;
  EXPECT_EQ(o.Validate(), "RenderOptions.spp = 3: must be 1, 4 or 16");
  o.spp = 16;
  EXPECT_EQ(o.Validate(), "");
  o.width = 0;
  EXPECT_EQ(o.Validate(), "RenderOptions.width = 0: must be in [1, 32768]");
  o.width = 960;
  o.height = -5;
  EXPECT_EQ(o.Validate(), "RenderOptions.height = -5: must be in [1, 32768]");
  o.height = 640;
  o.threads = -1;
  EXPECT_EQ(o.Validate(), "RenderOptions.threads = -1: must be >= 0 (0 = all)");
  o.threads = 0;
  o.ambient = std::nanf("");
  EXPECT_NE(o.Validate().find("RenderOptions.ambient = nan"), std::string::npos) << o.Validate();
  o.ambient = 0.25f;
  o.background[1] = std::numeric_limits<float>::infinity();
  EXPECT_NE(o.Validate().find("RenderOptions.background[1]"), std::string::npos);
}

TEST(RendererTest, InvalidOptionsThrowUsageError) {
  Avatar avatar;
  test::AddQuad(&avatar, -1, -1, 1, 1, 0.0f);
  RenderOptions o;
  o.spp = 2;
  try {
    Renderer r(avatar, o);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kUsage);
    EXPECT_STREQ(e.what(), "RenderOptions.spp = 2: must be 1, 4 or 16");
  }
}

TEST(RendererTest, InconsistentAvatarIsAnInputError) {
  Avatar avatar;
  avatar.source = "bad.gltf";
  test::AddQuad(&avatar, -1, -1, 1, 1, 0.0f);
  avatar.indices[4] = 99;
  try {
    Renderer r(avatar, RenderOptions());
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kInput);
    EXPECT_STREQ(e.what(), "bad.gltf: indices[4] = 99: >= vertex count 4");
  }
  avatar.indices[4] = 2;
  avatar.triangle_material[1] = 5;
  EXPECT_THROW(Renderer(avatar, RenderOptions()), Error);
  avatar.triangle_material[1] = 0;
  avatar.materials[0].base_color_texture = 0;  // no textures
  EXPECT_THROW(Renderer(avatar, RenderOptions()), Error);
}

TEST(RendererTest, FrameWithWrongVertexCountIsAnInputError) {
  Avatar avatar;
  test::AddQuad(&avatar, -1, -1, 1, 1, 0.0f);
  Renderer r(avatar, RenderOptions());
  Frame frame = test::RestFrame(avatar);
  frame.positions.pop_back();
  Image image;
  try {
    r.Render(frame, &image);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kInput);
    EXPECT_STREQ(e.what(), "frame: positions.size() = 3: != avatar vertex count 4");
  }
}

}  // namespace
}  // namespace ae
