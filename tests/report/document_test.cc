// Tests bench/report/document.cc and plot.cc: both renderings of
// one document carry the same content, every text is escaped for where it
// goes (HTML, Markdown, a gnuplot string), and numbers gnuplot cannot draw
// become missing values.
#include <cmath>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "bench/report/document.h"
#include "bench/report/plot.h"

namespace {

using modalbench::report::Cell;
using modalbench::report::Document;
using modalbench::report::Table;

Document sample() {
  Document doc("Report <1>");
  doc.heading(2, "Errors & drift", "errors");
  doc.paragraph("theta < 1e-3 & x > 0 for 'paper'");
  doc.list({"a|b", "*bold*"});
  doc.table("caption_with_underscores",
            Table{{"variant", "value"},
                  {{Cell("mujoco:rk4"), Cell("1.5e-3", Cell::Tone::kNumber)},
                   {Cell("ode|x"), Cell("bad", Cell::Tone::kBad)}}});
  doc.figure({"figures/a.png", "Figure <a>", "caption \"q\"", {"data/a.csv", "plots/a.gp"}});
  return doc;
}

TEST(ReportDocumentTest, HtmlEscapesEveryTextAndLinksTheFigureAndItsFiles) {
  const std::string html = modalbench::report::render_html(sample());
  EXPECT_NE(html.find("<title>Report &lt;1&gt;</title>"), std::string::npos);
  EXPECT_NE(html.find("<h2 id=\"errors\">Errors &amp; drift</h2>"), std::string::npos);
  EXPECT_NE(html.find("<a href=\"#errors\">"), std::string::npos);  // the contents
  EXPECT_NE(html.find("theta &lt; 1e-3 &amp; x &gt; 0 for &#39;paper&#39;"), std::string::npos);
  EXPECT_NE(html.find("<td class=\"num\">1.5e-3</td>"), std::string::npos);
  EXPECT_NE(html.find("<td class=\"bad\">bad</td>"), std::string::npos);
  EXPECT_NE(html.find("<img src=\"figures/a.png\" alt=\"Figure &lt;a&gt;\">"), std::string::npos);
  EXPECT_NE(html.find("caption &quot;q&quot;"), std::string::npos);
  EXPECT_NE(html.find("<a href=\"data/a.csv\">data/a.csv</a>"), std::string::npos);
}

TEST(ReportDocumentTest, MarkdownEscapesMarkupAndKeepsTablesOnePerLine) {
  const std::string md = modalbench::report::render_markdown(sample());
  EXPECT_EQ(md.rfind("# Report &lt;1&gt;\n", 0), 0u);
  EXPECT_NE(md.find("## Errors &amp; drift"), std::string::npos);
  EXPECT_NE(md.find("- [Errors &amp; drift](#errors)"), std::string::npos);
  EXPECT_NE(md.find("- a\\|b\n- \\*bold\\*\n"), std::string::npos);
  EXPECT_NE(md.find("**caption\\_with\\_underscores**"), std::string::npos);
  EXPECT_NE(md.find("| variant | value |\n| --- | --- |\n| mujoco:rk4 | 1.5e-3 |\n| ode\\|x | "
                    "**bad** |\n"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("![Figure &lt;a&gt;](figures/a.png)"), std::string::npos);
  EXPECT_NE(md.find("[data/a.csv](data/a.csv)"), std::string::npos);
}

TEST(ReportPlotTest, GnuplotStringsAndNumbers) {
  EXPECT_EQ(modalbench::report::gp_quote("it's a_b\nc"), "'it''s a_bc'");
  EXPECT_EQ(modalbench::report::csv_number(std::numeric_limits<double>::quiet_NaN()), "");
  EXPECT_EQ(modalbench::report::csv_number(INFINITY), "");
  EXPECT_EQ(modalbench::report::csv_number(0.1), "0.1");
  EXPECT_EQ(modalbench::report::file_id("simbody:semi/explicit euler"),
            "simbody-semi-explicit-euler");
}

}  // namespace

namespace {

TEST(ReportDocumentTest, PreformattedTextAndLinksKeepTheirCharactersInBothRenderings) {
  Document doc("t");
  doc.preformatted("a < b\n  ``` x & y");
  doc.paragraph("see <it>:", "model & spec", "model.md");
  const std::string html = modalbench::report::render_html(doc);
  EXPECT_NE(html.find("<pre>a &lt; b\n  ``` x &amp; y</pre>"), std::string::npos) << html;
  EXPECT_NE(html.find("<p>see &lt;it&gt;: <a href=\"model.md\">model &amp; spec</a></p>"),
            std::string::npos);
  const std::string md = modalbench::report::render_markdown(doc);
  // The fence outlasts the text's own run of backquotes; the text is kept as it is.
  EXPECT_NE(md.find("````\na < b\n  ``` x & y\n````\n"), std::string::npos) << md;
  EXPECT_NE(md.find("see &lt;it&gt;: [model &amp; spec](model.md)"), std::string::npos) << md;
}

}  // namespace
