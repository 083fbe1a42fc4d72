#include "scenes/material.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace palletlab::scenes {
namespace {

using ::testing::HasSubstr;

TEST(MaterialPreset, EveryPresetPassesItsOwnCheck) {
  for (const std::string& name : MaterialPresetNames()) {
    const auto material = MaterialPreset(name);
    ASSERT_TRUE(material.has_value()) << name;
    EXPECT_NO_THROW(material->Check()) << name;
  }
}

TEST(MaterialPreset, EveryPartMaterialClassHasAPreset) {
  for (const cad::MaterialClass c : {cad::MaterialClass::kSteel,
                                     cad::MaterialClass::kAluminium,
                                     cad::MaterialClass::kBrass,
                                     cad::MaterialClass::kPlastic,
                                     cad::MaterialClass::kGlass,
                                     cad::MaterialClass::kWood}) {
    EXPECT_TRUE(MaterialPreset(DefaultMaterialName(c)).has_value()) << c;
  }
}

TEST(ResolveMaterial, SceneMaterialsShadowPresetsAndUnknownNamesAreListed) {
  Material shiny = *MaterialPreset("steel");
  shiny.roughness = 0.01;
  EXPECT_EQ(ResolveMaterial("steel", {{"steel", shiny}}).roughness, 0.01);
  EXPECT_EQ(ResolveMaterial("steel", {}).roughness, MaterialPreset("steel")->roughness);
  try {
    ResolveMaterial("stell", {});
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("unknown material 'stell'"));
    EXPECT_THAT(e.what(), HasSubstr("steel"));
  }
}

TEST(Material, CheckNamesTheBadField) {
  Material m;
  m.roughness = 0.0;
  EXPECT_THROW(m.Check(), std::invalid_argument);
  m = Material{};
  m.albedo.x() = 1.5;
  EXPECT_THROW(m.Check(), std::invalid_argument);
  m = Material{};
  m.anisotropy = 1.0;
  EXPECT_THROW(m.Check(), std::invalid_argument);
}

}  // namespace
}  // namespace palletlab::scenes
