#include "bench/report/document.h"

#include <algorithm>

#include <fmt/format.h>

namespace modalbench::report {

namespace {

// The page's style: readable tables and figures that fit the window.
// Number cells longer than this (a value with its variant and step) may wrap.
constexpr std::size_t kLongCell = 16;

constexpr const char* kStyle = R"(
body { font-family: "DejaVu Sans", Helvetica, Arial, sans-serif; max-width: 1250px;
       margin: 1.5em auto; padding: 0 1em; color: #222; line-height: 1.45; }
h1 { border-bottom: 2px solid #444; padding-bottom: .2em; }
h2 { border-bottom: 1px solid #bbb; margin-top: 2em; padding-bottom: .15em; }
h3 { margin-top: 1.6em; }
.table { overflow-x: auto; margin: .6em 0 1.4em; }
table { border-collapse: collapse; font-size: 0.86em; }
caption { caption-side: top; text-align: left; font-weight: bold; padding: .3em 0; }
th, td { border: 1px solid #ccc; padding: .22em .5em; vertical-align: top; }
th { background: #eef1f5; text-align: left; }
tr:nth-child(even) td { background: #fafafa; }
td.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
td.long { white-space: normal; }
td.good { background: #e5f5e0 !important; }
td.bad { background: #fde0dd !important; color: #8b0000; font-weight: bold; }
td.note { color: #555; font-size: .95em; }
td.best { font-weight: bold; background: #e5f5e0 !important; }
figure { margin: 1em 0 2em; }
figure img { max-width: 100%; height: auto; border: 1px solid #ddd; }
figcaption { font-size: .9em; color: #333; margin-top: .3em; }
figcaption .files { color: #666; font-size: .92em; }
nav { font-size: .9em; margin: .4em 0 1em; }
nav h2 { display: inline; font-size: 1em; border: 0; margin: 0; padding: 0; }
nav ul { display: inline; margin: 0; padding: 0; }
nav li { display: inline; }
details { margin: .5em 0 1em; }
summary { cursor: pointer; color: #1a4f8a; }
nav li + li::before { content: " \00b7  "; }
pre { background: #f6f8fa; border: 1px solid #ddd; padding: .6em .8em; overflow-x: auto;
      font-size: .88em; line-height: 1.3; }
code { background: #f3f3f3; padding: 0 .2em; }
)";

std::string html_cell_class(Cell::Tone tone) {
  switch (tone) {
    case Cell::Tone::kNumber:
      return " class=\"num\"";
    case Cell::Tone::kGood:
      return " class=\"good\"";
    case Cell::Tone::kBad:
      return " class=\"bad\"";
    case Cell::Tone::kNote:
      return " class=\"note\"";
    case Cell::Tone::kBest:
      return " class=\"num best\"";
    case Cell::Tone::kPlain:
      break;
  }
  return "";
}

// A table cell's text for a pipe table: no line breaks, '|' escaped.
std::string markdown_cell(const std::string& text) {
  std::string one_line;
  for (char c : text) one_line += (c == '\n' || c == '\r') ? ' ' : c;
  return escape_markdown(one_line);
}

}  // namespace

void Document::heading(int level, std::string text, std::string anchor) {
  Block b;
  b.kind = Block::Kind::kHeading;
  b.level = level;
  b.text = std::move(text);
  b.anchor = std::move(anchor);
  blocks_.push_back(std::move(b));
}

void Document::paragraph(std::string text) {
  Block b;
  b.kind = Block::Kind::kParagraph;
  b.text = std::move(text);
  blocks_.push_back(std::move(b));
}

void Document::paragraph(std::string text, std::string label, std::string href) {
  paragraph(std::move(text));
  blocks_.back().link_label = std::move(label);
  blocks_.back().link = std::move(href);
}

void Document::preformatted(std::string text) {
  Block b;
  b.kind = Block::Kind::kPreformatted;
  b.text = std::move(text);
  blocks_.push_back(std::move(b));
}

void Document::list(std::vector<std::string> items) {
  Block b;
  b.kind = Block::Kind::kList;
  b.items = std::move(items);
  blocks_.push_back(std::move(b));
}

void Document::table(std::string caption, Table t) {
  Block b;
  b.kind = Block::Kind::kTable;
  b.text = std::move(caption);
  b.table = std::move(t);
  blocks_.push_back(std::move(b));
}

void Document::fold(std::string summary) {
  Block b;
  b.kind = Block::Kind::kFoldBegin;
  b.text = std::move(summary);
  blocks_.push_back(std::move(b));
}

void Document::unfold() {
  Block b;
  b.kind = Block::Kind::kFoldEnd;
  blocks_.push_back(std::move(b));
}

void Document::fold_since(std::size_t first, std::string summary) {
  if (first >= blocks_.size()) return;
  Block b;
  b.kind = Block::Kind::kFoldBegin;
  b.text = std::move(summary);
  blocks_.insert(blocks_.begin() + static_cast<std::ptrdiff_t>(first), std::move(b));
  unfold();
}

void Document::figure(FigureRef f) {
  Block b;
  b.kind = Block::Kind::kFigure;
  b.figure = std::move(f);
  blocks_.push_back(std::move(b));
}

namespace {

// The HTML entity for `c` (one of & < > " '), or null.
const char* html_entity(char c) {
  switch (c) {
    case '&':
      return "&amp;";
    case '<':
      return "&lt;";
    case '>':
      return "&gt;";
    case '"':
      return "&quot;";
    case '\'':
      return "&#39;";
    default:
      return nullptr;
  }
}

}  // namespace

std::string escape_html(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    const char* entity = html_entity(c);
    if (entity != nullptr) {
      out += entity;
    } else {
      out += c;
    }
  }
  return out;
}

std::string escape_markdown(const std::string& text) {
  // Markdown's inline markup, escaped with a backslash; & < > as entities
  // (a code-hosting site renders Markdown's raw HTML).
  static constexpr std::string_view kMarkup = "\\`*_{}[]#!|~";
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    const char* entity = c == '"' || c == '\'' ? nullptr : html_entity(c);
    if (entity != nullptr) {
      out += entity;
    } else if (kMarkup.find(c) != std::string_view::npos) {
      out += '\\';
      out += c;
    } else {
      out += c;
    }
  }
  return out;
}

std::string render_html(const Document& doc) {
  std::string out = fmt::format(
      "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
      "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
      "<title>{}</title>\n<style>{}</style>\n</head>\n<body>\n<h1>{}</h1>\n",
      escape_html(doc.title()), kStyle, escape_html(doc.title()));
  // Contents: the second-level headings.
  out += "<nav><h2 id=\"contents\">Contents:</h2>\n<ul>\n";
  for (const Block& b : doc.blocks()) {
    if (b.kind == Block::Kind::kHeading && b.level == 2) {
      out += fmt::format("<li><a href=\"#{}\">{}</a></li>\n", escape_html(b.anchor),
                         escape_html(b.text));
    }
  }
  out += "</ul></nav>\n";
  for (const Block& b : doc.blocks()) {
    switch (b.kind) {
      case Block::Kind::kHeading:
        out += fmt::format("<h{0} id=\"{1}\">{2}</h{0}>\n", b.level, escape_html(b.anchor),
                           escape_html(b.text));
        break;
      case Block::Kind::kParagraph:
        out +=
            fmt::format("<p>{}{}</p>\n", escape_html(b.text),
                        b.link.empty() ? ""
                                       : fmt::format(" <a href=\"{}\">{}</a>", escape_html(b.link),
                                                     escape_html(b.link_label)));
        break;
      case Block::Kind::kPreformatted:
        out += fmt::format("<pre>{}</pre>\n", escape_html(b.text));
        break;
      case Block::Kind::kList:
        out += "<ul>\n";
        for (const std::string& item : b.items) {
          out += fmt::format("<li>{}</li>\n", escape_html(item));
        }
        out += "</ul>\n";
        break;
      case Block::Kind::kTable: {
        out += fmt::format("<div class=\"table\"><table>\n<caption>{}</caption>\n<thead><tr>",
                           escape_html(b.text));
        for (const std::string& h : b.table.header) {
          out += fmt::format("<th>{}</th>", escape_html(h));
        }
        out += "</tr></thead>\n<tbody>\n";
        for (const auto& row : b.table.rows) {
          out += "<tr>";
          for (const Cell& c : row) {
            // A long number cell may wrap, so that a wide table fits the page.
            const bool long_number = c.tone == Cell::Tone::kNumber && c.text.size() > kLongCell;
            out += fmt::format(
                "<td{}>{}</td>",
                long_number ? std::string(" class=\"num long\"") : html_cell_class(c.tone),
                escape_html(c.text));
          }
          out += "</tr>\n";
        }
        out += "</tbody>\n</table></div>\n";
        break;
      }
      case Block::Kind::kFigure: {
        const FigureRef& f = b.figure;
        std::string files;
        for (const std::string& s : f.sources) {
          files += fmt::format("{}<a href=\"{}\">{}</a>", files.empty() ? "" : ", ", escape_html(s),
                               escape_html(s));
        }
        out += fmt::format(
            "<figure>\n<img src=\"{}\" alt=\"{}\">\n<figcaption><b>{}</b> "
            "{}<br><span class=\"files\">Drawn from {}</span></figcaption>\n</figure>\n",
            escape_html(f.image), escape_html(f.title), escape_html(f.title),
            escape_html(f.caption), files);
        break;
      }
      case Block::Kind::kFoldBegin:
        out += fmt::format("<details><summary>{}</summary>\n", escape_html(b.text));
        break;
      case Block::Kind::kFoldEnd:
        out += "</details>\n";
        break;
    }
  }
  out += "</body>\n</html>\n";
  return out;
}

namespace {

// A Markdown code fence longer than any run of backquotes in `text`.
std::string code_fence(const std::string& text) {
  std::size_t longest = 0, run = 0;
  for (char c : text) {
    run = c == '`' ? run + 1 : 0;
    longest = std::max(longest, run);
  }
  return std::string(std::max<std::size_t>(3, longest + 1), '`');
}

}  // namespace

std::string render_markdown(const Document& doc) {
  std::string out = fmt::format("# {}\n\n", escape_markdown(doc.title()));
  out += "Contents:\n\n";
  for (const Block& b : doc.blocks()) {
    if (b.kind == Block::Kind::kHeading && b.level == 2) {
      out += fmt::format("- [{}](#{})\n", escape_markdown(b.text), b.anchor);
    }
  }
  out += "\n";
  for (const Block& b : doc.blocks()) {
    switch (b.kind) {
      case Block::Kind::kHeading:
        // An explicit anchor, so the contents' links hold whatever the text.
        out += fmt::format("<a id=\"{}\"></a>\n\n{} {}\n\n", escape_html(b.anchor),
                           std::string(static_cast<std::size_t>(b.level), '#'),
                           escape_markdown(b.text));
        break;
      case Block::Kind::kParagraph:
        out += fmt::format(
            "{}{}\n\n", escape_markdown(b.text),
            b.link.empty() ? "" : fmt::format(" [{}]({})", escape_markdown(b.link_label), b.link));
        break;
      case Block::Kind::kPreformatted:
        out += fmt::format("{0}\n{1}\n{0}\n\n", code_fence(b.text), b.text);
        break;
      case Block::Kind::kList:
        for (const std::string& item : b.items) out += fmt::format("- {}\n", escape_markdown(item));
        out += "\n";
        break;
      case Block::Kind::kTable: {
        out += fmt::format("**{}**\n\n|", escape_markdown(b.text));
        for (const std::string& h : b.table.header) out += fmt::format(" {} |", markdown_cell(h));
        out += "\n|";
        for (std::size_t i = 0; i < b.table.header.size(); ++i) out += " --- |";
        out += "\n";
        for (const auto& row : b.table.rows) {
          out += "|";
          for (const Cell& c : row) {
            const std::string text = markdown_cell(c.text);
            out += c.tone == Cell::Tone::kBad || c.tone == Cell::Tone::kBest
                       ? fmt::format(" **{}** |", text)
                       : fmt::format(" {} |", text);
          }
          out += "\n";
        }
        out += "\n";
        break;
      }
      case Block::Kind::kFigure: {
        const FigureRef& f = b.figure;
        std::string files;
        for (const std::string& s : f.sources) {
          files += fmt::format("{}[{}]({})", files.empty() ? "" : ", ", escape_markdown(s), s);
        }
        out += fmt::format("![{}]({})\n\n**{}** {} Drawn from {}.\n\n", escape_markdown(f.title),
                           f.image, escape_markdown(f.title), escape_markdown(f.caption), files);
        break;
      }
      case Block::Kind::kFoldBegin:
        out += fmt::format("<details><summary>{}</summary>\n\n", escape_html(b.text));
        break;
      case Block::Kind::kFoldEnd:
        out += "</details>\n\n";
        break;
    }
  }
  return out;
}

}  // namespace modalbench::report
