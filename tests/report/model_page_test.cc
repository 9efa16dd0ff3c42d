// Tests model.html, docs/model.md as a page: tables render as tables, links
// to anchors land on a heading's id, and links to repository files (which a
// results folder does not hold) become their text and path with no href.
#include "bench/report/model_page.h"

#include <gtest/gtest.h>

#include <regex>
#include <set>
#include <string>

#include "bench/report/sections.h"

namespace modalbench::report {
namespace {

std::set<std::string> matches(const std::string& html, const std::regex& re) {
  std::set<std::string> out;
  for (auto it = std::sregex_iterator(html.begin(), html.end(), re); it != std::sregex_iterator();
       ++it) {
    out.insert((*it)[1].str());
  }
  return out;
}

std::set<std::string> ids(const std::string& html) {
  return matches(html, std::regex("id=\"([^\"]*)\""));
}

std::set<std::string> hrefs(const std::string& html) {
  return matches(html, std::regex("href=\"([^\"]*)\""));
}

TEST(ModelPage, IsAWholePageWithNoScriptOrNetwork) {
  const std::string html = model_html("# Title\n\ntext\n", "abc123");
  EXPECT_TRUE(html.starts_with("<!DOCTYPE html>")) << html;
  EXPECT_NE(html.find("<style>"), std::string::npos);
  EXPECT_NE(html.find("abc123"), std::string::npos);
  EXPECT_EQ(html.find("<script"), std::string::npos);
  EXPECT_EQ(html.find("<link"), std::string::npos);
  EXPECT_EQ(html.find("src="), std::string::npos);
  EXPECT_TRUE(html.ends_with("</html>\n"));
}

TEST(ModelPage, TableRendersAsTable) {
  const std::string html = model_html("| a | b |\n|---|---|\n| 1 | x < y |\n", "c");
  EXPECT_NE(html.find("<table>"), std::string::npos) << html;
  EXPECT_NE(html.find("<th>a</th>"), std::string::npos) << html;
  EXPECT_NE(html.find("<td>x &lt; y</td>"), std::string::npos) << html;
}

TEST(ModelPage, HeadingIdsAreGitHubs) {
  EXPECT_EQ(heading_id("5. Errata in the paper"), "5-errata-in-the-paper");
  EXPECT_EQ(heading_id("Cost to accuracy &amp; efficiency (CPU)"),
            "cost-to-accuracy--efficiency-cpu");
  EXPECT_EQ(heading_id("snake_case and-dash"), "snake_case-and-dash");
  const std::string html = model_html(
      "# Top\n\nSee [the errata](#5-errata-in-the-paper).\n\n## 5. Errata in the paper\n\n"
      "### Notes\n\n## Other\n\n### Notes\n",
      "c");
  EXPECT_NE(html.find("<a href=\"#5-errata-in-the-paper\">the errata</a>"), std::string::npos)
      << html;
  EXPECT_NE(html.find("<h2 id=\"5-errata-in-the-paper\">5. Errata in the paper</h2>"),
            std::string::npos)
      << html;
  // A repeated heading is numbered as GitHub numbers it.
  EXPECT_NE(html.find("<h3 id=\"notes\">"), std::string::npos) << html;
  EXPECT_NE(html.find("<h3 id=\"notes-1\">"), std::string::npos) << html;
}

TEST(ModelPage, RepositoryLinkBecomesTextAndPath) {
  const std::string html = model_html(
      "The [sweeps](sweeps.md#runs) page, [`core/model.cc`](../core/model.cc) and "
      "[the site](https://example.org/); [`scenarios/*.toml`](../scenarios/).\n",
      "c");
  EXPECT_NE(html.find("sweeps (<code>docs/sweeps.md</code> in the repository) page"),
            std::string::npos)
      << html;
  // Text that is the path already is not followed by it again.
  EXPECT_NE(html.find("<code>core/model.cc</code> and"), std::string::npos) << html;
  EXPECT_EQ(html.find("core/model.cc</code> (<code>"), std::string::npos) << html;
  EXPECT_NE(html.find("<code>scenarios/*.toml</code>.</p>"), std::string::npos) << html;
  EXPECT_EQ(hrefs(html), std::set<std::string>{"https://example.org/"}) << html;
}

// docs/model.md as it is compiled in: every link left is to an anchor of the
// page (or the web), and every anchor is a heading's id.
TEST(ModelPage, SpecificationLinksAllResolve) {
  const std::string html = model_html(model_specification(), "c");
  EXPECT_NE(html.find("<table>"), std::string::npos);
  const std::set<std::string> targets = ids(html);
  int internal = 0;
  for (const std::string& href : hrefs(html)) {
    if (href.starts_with('#')) {
      ++internal;
      EXPECT_TRUE(targets.contains(href.substr(1))) << href;
    } else {
      EXPECT_NE(href.find("://"), std::string::npos) << href;
    }
  }
  EXPECT_GT(internal, 0);
  EXPECT_EQ(html.find("../"), std::string::npos);
}

}  // namespace
}  // namespace modalbench::report
