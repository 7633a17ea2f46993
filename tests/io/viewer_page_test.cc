// SPDX-License-Identifier: MIT
// io/viewer_page.h: base64, the page's inline data, and the errors for what cannot be shown.
#include "bodyfit/io/viewer_page.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "bodyfit/core/error.h"

namespace bodyfit {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

TEST(ViewerPage, Base64MatchesRfc4648) {  // the test vectors of RFC 4648, section 10
  EXPECT_EQ(Base64(""), "");
  EXPECT_EQ(Base64("f"), "Zg==");
  EXPECT_EQ(Base64("fo"), "Zm8=");
  EXPECT_EQ(Base64("foo"), "Zm9v");
  EXPECT_EQ(Base64("foob"), "Zm9vYg==");
  EXPECT_EQ(Base64("fooba"), "Zm9vYmE=");
  EXPECT_EQ(Base64("foobar"), "Zm9vYmFy");
  EXPECT_EQ(Base64(std::string("\xff\xfe\x00\x01", 4)), "//4AAQ==");
}

ViewerScripts FakeScripts() {
  ViewerScripts s;
  s.three = "var THREE = {};";
  s.gltf_loader = "/* loader */";
  s.orbit_controls = "/* controls */";
  return s;
}

ViewerPhoto OnePhoto() {
  ViewerPhoto photo;
  photo.name = "photo";
  photo.camera = PinholeCamera::FromImageSize(640, 480);
  ViewerPerson person;
  person.label = "person 0";
  person.glb = "glTF";
  person.fields = {{"2D error (px)", 2.5}, {"prior", "</script><script>alert(1)</script>"}};
  photo.people.push_back(person);
  return photo;
}

TEST(ViewerPage, HoldsTheScriptsAndTheDataWithoutClosingItsScriptElement) {
  const std::string html = ViewerPageHtml({OnePhoto()}, FakeScripts(), "a <title>");
  EXPECT_THAT(html, HasSubstr("<title>a &lt;title&gt;</title>"));
  EXPECT_THAT(html, HasSubstr("var THREE = {};"));
  EXPECT_THAT(html, HasSubstr("/* controls */"));
  EXPECT_THAT(html, HasSubstr("\"glb\":\"Z2xURg==\""));
  EXPECT_THAT(html, HasSubstr("\"width\":640"));
  // The string from the data stays inside the data element: '<' is written \u003c there.
  EXPECT_THAT(html, HasSubstr("\\u003c/script>\\u003cscript>alert(1)"));
  EXPECT_THAT(html, Not(HasSubstr("alert(1)</script>")));
  EXPECT_THAT(html, HasSubstr("PhotoProjection"));  // the page's own script (io/viewer/viewer.js)
  EXPECT_THAT(html, HasSubstr("Copyright (c) 2010-2017 three.js authors"));  // three.js's licence
}

TEST(ViewerPage, RefusesWhatItCannotShow) {
  EXPECT_THROW(ViewerPageHtml({}, FakeScripts(), "t"), Error);
  ViewerPhoto nobody = OnePhoto();
  nobody.people.clear();
  EXPECT_THROW(ViewerPageHtml({nobody}, FakeScripts(), "t"), Error);
  ViewerPhoto no_size = OnePhoto();
  no_size.camera.width = 0;
  EXPECT_THROW(ViewerPageHtml({no_size}, FakeScripts(), "t"), Error);
  ViewerScripts missing = FakeScripts();
  missing.missing = "no libjs-three";
  try {
    ViewerPageHtml({OnePhoto()}, missing, "t");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("no libjs-three"));
  }
}

TEST(ViewerPage, BundledScriptsAreThreeJs111WhereTheBuildFoundThem) {
  const ViewerScripts& s = BundledViewerScripts();
  if (!s.missing.empty()) GTEST_SKIP() << s.missing;
  EXPECT_THAT(s.three, HasSubstr("REVISION=\"111\""));
  EXPECT_THAT(s.gltf_loader, HasSubstr("GLTFLoader"));
  EXPECT_THAT(s.orbit_controls, HasSubstr("OrbitControls"));
}

}  // namespace
}  // namespace bodyfit
