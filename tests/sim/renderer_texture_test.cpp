// Textures and specular highlights of the OSMesa renderer, against the shading model
// written out by hand.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "scenecheck/sim/camera.h"
#include "scenecheck/sim/renderer.h"
#include "scenecheck/sim/texture.h"

namespace scenecheck::sim {
namespace {

using perception::CameraIntrinsics;

CameraIntrinsics Vga() { return CameraIntrinsics(640, 480, 525.0, 525.0, 319.5, 239.5, 0.3, 8.0); }

// albedo * light colour * (ambient + intensity * n.l) as BGR bytes.
cv::Vec3b Shaded(const Rgb& albedo, const Light& light, double n_dot_l) {
  const double shade = light.ambient + light.intensity * std::max(0.0, n_dot_l);
  cv::Vec3b bgr;
  for (int c = 0; c < 3; ++c) {
    bgr[2 - c] = static_cast<std::uint8_t>(
        std::clamp(std::lround(albedo[c] * light.colour_rgb[c] * shade), 0L, 255L));
  }
  return bgr;
}

void ExpectNear(const cv::Vec3b& actual, const cv::Vec3b& expected, int tolerance,
                const char* what) {
  for (int c = 0; c < 3; ++c)
    EXPECT_NEAR(actual[c], expected[c], tolerance) << what << " channel " << c;
}

// A 0.2 m atlas box seen face-on along +x from 0.9 m: the camera sees its -x face, whose
// atlas cell (cell 0) is red on its left half and blue on its right half; every other
// cell is green. On screen the face spans about 117 pixels around the centre.
struct TexturedFace {
  std::unique_ptr<Renderer> renderer = MakeOsMesaRenderer();
  Eigen::Isometry3d X_WC = LookAt({-1.0, 0.0, 0.1}, {0.0, 0.0, 0.1});
  Light light;
  TexturedFace() {
    light.direction_W = {-1.0, 0.0, 0.0};  // straight at the face: n . l = 1
    light.ambient = 0.3;
    light.intensity = 0.6;
    light.colour_rgb = {1.0, 0.9, 0.8};
  }
  static std::shared_ptr<const Texture> HalfAndHalf() {
    const int cell = 16;
    std::vector<std::uint8_t> rgb(3 * cell * 3 * cell * 2);
    for (int y = 0; y < 2 * cell; ++y) {
      for (int x = 0; x < 3 * cell; ++x) {
        Rgb c{0, 200, 0};
        if (x < cell && y < cell) c = x < cell / 2 ? Rgb{220, 30, 30} : Rgb{30, 30, 220};
        std::copy(c.begin(), c.end(), rgb.begin() + 3 * (y * 3 * cell + x));
      }
    }
    return MakeTexture(3 * cell, 2 * cell, std::move(rgb));
  }
  RenderOutput Draw(int mesh, int texture = -1) {
    RenderOutput out;
    RenderItem item{mesh, Eigen::Isometry3d::Identity(), Eigen::Vector3d::Ones(), std::nullopt, 1};
    item.texture = texture;
    renderer->Render({item}, Vga(), X_WC, light, &out);
    return out;
  }
};

TEST(OsMesaRendererTexture, TheTextureIsTheAlbedoWhereTheFaceShowsIt) {
  TexturedFace view;
  TriangleMesh box = MakeAtlasBox({0.2, 0.2, 0.2});
  box.texture = TexturedFace::HalfAndHalf();
  const RenderOutput out = view.Draw(view.renderer->AddMesh(box));
  // Image right is -y, the -x face's own right: its left half is on the left.
  ExpectNear(out.bgr.at<cv::Vec3b>(240, 290), Shaded({220, 30, 30}, view.light, 1.0), 1, "left");
  ExpectNear(out.bgr.at<cv::Vec3b>(240, 350), Shaded({30, 30, 220}, view.light, 1.0), 1, "right");
  // No pixel of the face shows another cell's green, even at its edges (the margins).
  for (int v = 0; v < out.bgr.rows; ++v) {
    for (int u = 0; u < out.bgr.cols; ++u) {
      if (out.instance.at<std::uint16_t>(v, u) == 0) continue;
      const cv::Vec3b c = out.bgr.at<cv::Vec3b>(v, u);
      EXPECT_LT(c[1], c[0] + c[2] + 10) << "green at " << u << ", " << v;
    }
  }
}

TEST(OsMesaRendererTexture, AMinifiedTextureShowsItsMeanNotItsAliases) {
  // The face's cell, 256 texels of a one-texel red / blue checker, drawn about 117 pixels
  // wide: each pixel covers 2.2 texels, so the mipmap of 2 x 2 means is sampled, which is
  // the checker's mean colour everywhere. Without mipmaps the pixels alias to red, blue
  // or any mix; with broken ones they are dark.
  TexturedFace view;
  const int cell = 256;
  std::vector<std::uint8_t> rgb(static_cast<std::size_t>(3 * cell * 2 * cell * 3));
  for (int y = 0; y < 2 * cell; ++y) {
    for (int x = 0; x < 3 * cell; ++x) {
      Rgb c{0, 200, 0};
      if (x < cell && y < cell) c = (x + y) % 2 == 0 ? Rgb{220, 30, 30} : Rgb{30, 30, 220};
      std::copy(c.begin(), c.end(), rgb.begin() + 3 * (y * 3 * cell + x));
    }
  }
  TriangleMesh box = MakeAtlasBox({0.2, 0.2, 0.2});
  box.texture = MakeTexture(3 * cell, 2 * cell, std::move(rgb));
  const RenderOutput out = view.Draw(view.renderer->AddMesh(box));
  const cv::Vec3b mean = Shaded({125, 30, 125}, view.light, 1.0);
  for (int v = 200; v <= 280; v += 8) {
    for (int u = 280; u <= 360; u += 8) {
      ExpectNear(out.bgr.at<cv::Vec3b>(v, u), mean, 3, "minified checker");
    }
  }
}

TEST(OsMesaRendererTexture, ATextureChangesNeitherDepthNorInstances) {
  TexturedFace view;
  TriangleMesh box = MakeAtlasBox({0.2, 0.2, 0.2});
  const int plain = view.renderer->AddMesh(box);
  box.texture = TexturedFace::HalfAndHalf();
  const int textured = view.renderer->AddMesh(box);
  const RenderOutput a = view.Draw(plain), b = view.Draw(textured);
  EXPECT_EQ(cv::norm(a.depth, b.depth, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(a.instance, b.instance, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(a.bgr, b.bgr, cv::NORM_INF), 100.0) << "but the colours, yes";
}

TEST(OsMesaRendererTexture, AnItemsTextureReplacesTheMeshsOwnAndCanBeReleased) {
  TexturedFace view;
  TriangleMesh box = MakeAtlasBox({0.2, 0.2, 0.2});
  box.texture = MakeTexture(1, 1, {250, 250, 250});
  const int mesh = view.renderer->AddMesh(box);
  const int texture = view.renderer->AddTexture(*TexturedFace::HalfAndHalf());
  const RenderOutput out = view.Draw(mesh, texture);
  ExpectNear(out.bgr.at<cv::Vec3b>(240, 290), Shaded({220, 30, 30}, view.light, 1.0), 1, "item's");
  ExpectNear(view.Draw(mesh).bgr.at<cv::Vec3b>(240, 290), Shaded({250, 250, 250}, view.light, 1.0),
             1, "mesh's own");
  view.renderer->ReleaseTexture(texture);
  EXPECT_THROW(view.Draw(mesh, texture), std::invalid_argument);
  EXPECT_THROW(view.renderer->ReleaseTexture(texture + 5), std::invalid_argument);
  // A mesh without texture coordinates cannot take one.
  const int bare = view.renderer->AddMesh(MakeBox({0.2, 0.2, 0.2}, {1, 2, 3}));
  const int other = view.renderer->AddTexture(*TexturedFace::HalfAndHalf());
  EXPECT_THROW(view.Draw(bare, other), std::invalid_argument);
}

TEST(OsMesaRendererTexture, AGlossySurfaceAddsTheLightsHighlightWhereItMirrorsIt) {
  std::unique_ptr<Renderer> renderer = MakeOsMesaRenderer();
  const int sphere = renderer->AddMesh(MakeSphere(0.2, 0.0, {120, 60, 40}, 96, 48));
  const Eigen::Isometry3d X_WC = LookAt({-1.0, 0.0, 0.1}, {0.0, 0.0, 0.1});
  Light light;
  light.direction_W = {-1.0, 0.0, 0.0};  // from the camera: the mirror point faces it
  light.ambient = 0.2;
  light.intensity = 0.6;
  light.colour_rgb = {1.0, 1.0, 1.0};
  auto draw = [&](double gloss) {
    RenderItem item{sphere, Eigen::Isometry3d::Identity(), Eigen::Vector3d::Ones(), std::nullopt,
                    1};
    item.gloss = gloss;
    item.shininess = 40.0;
    RenderOutput out;
    renderer->Render({item}, Vga(), X_WC, light, &out);
    return out;
  };
  const RenderOutput matte = draw(0.0), glossy = draw(0.5);
  // At the sphere's centre (0.1 m up, facing the camera) n = l = v: n . h = 1 and the
  // highlight adds gloss * intensity * 255 = 76.5 to every channel.
  const cv::Vec3b m = matte.bgr.at<cv::Vec3b>(240, 320), g = glossy.bgr.at<cv::Vec3b>(240, 320);
  ExpectNear(m, Shaded({120, 60, 40}, light, 1.0), 2, "matte");
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(g[c] - m[c], 76.5, 3.0) << "channel " << c;
  // Where the normal is 60 degrees off the light, n . h is about 0.5: 0.5^40 adds nothing.
  // That point lies 0.1 sin 60 deg to the side, at depth 1 - 0.1 cos 60 deg.
  const int rim = 320 + static_cast<int>(std::lround(0.1 * std::sin(M_PI / 3) * 525.0 /
                                                     (1.0 - 0.1 * std::cos(M_PI / 3))));
  const cv::Vec3b mr = matte.bgr.at<cv::Vec3b>(240, rim), gr = glossy.bgr.at<cv::Vec3b>(240, rim);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(gr[c], mr[c], 1) << "rim channel " << c;
  EXPECT_THROW(draw(1.5), std::invalid_argument);
}

}  // namespace
}  // namespace scenecheck::sim
