#include "api/auth.hpp"

#include <gtest/gtest.h>

namespace rfgrasp::api {
namespace {

TEST(AuthTest, OpenAuthorizerAdmitsEveryoneAsAdmin) {
  auto a = Authorizer::open();
  EXPECT_FALSE(a.enabled());
  EXPECT_EQ(a.authenticate("")->role, Role::kAdmin);
}

TEST(AuthTest, TokensMapToRoles) {
  auto a = Authorizer::fromYaml(R"(
tokens:
  - {name: dash, token: "viewer-token-1", role: viewer}
  - {name: wms, token: "operator-token-1", role: operator}
)",
                                "auth.yaml");
  ASSERT_TRUE(a) << a.error().message;
  EXPECT_EQ(a->authenticate("Bearer operator-token-1")->name, "wms");
  EXPECT_EQ(a->authenticate("Bearer viewer-token-1")->role, Role::kViewer);
  EXPECT_FALSE(a->authenticate("Bearer nope-nope-nope"));
  EXPECT_FALSE(a->authenticate("operator-token-1"));
  EXPECT_FALSE(a->authenticate(""));
}

TEST(AuthTest, BadFilesSayWhatToFix) {
  EXPECT_EQ(Authorizer::fromYaml("tokens: [{name: x, token: short, role: admin}]", "a.yaml")
                .error()
                .message,
            "a.yaml: tokens[0].token: expected a secret of at least 8 characters");
  EXPECT_EQ(Authorizer::fromYaml("tokens: [{name: x, token: longenough, role: root}]", "a.yaml")
                .error()
                .message,
            "a.yaml: tokens[0].role: expected one of viewer, operator, admin, got 'root'");
  EXPECT_EQ(Authorizer::fromYaml("tokens: []", "a.yaml").error().message,
            "a.yaml: tokens: expected at least one token (remove the auth file to run open)");
}

}  // namespace
}  // namespace rfgrasp::api
