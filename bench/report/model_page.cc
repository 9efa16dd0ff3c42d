// Renders the specification with md4c (its HTML renderer parses and escapes;
// nothing here parses Markdown) and then edits two things md4c leaves as the
// Markdown had them: headings without ids, and links to repository files.
#include "bench/report/model_page.h"

#include <md4c-html.h>

#include <cctype>
#include <filesystem>
#include <map>
#include <stdexcept>

#include <fmt/format.h>

namespace modalbench::report {

namespace {

constexpr const char* kStyle =
    "body{font-family:sans-serif;max-width:52em;margin:1em auto;padding:0 1em;"
    "line-height:1.45;color:#222}"
    "table{border-collapse:collapse;margin:0.5em 0}"
    "th,td{border:1px solid #bbb;padding:0.2em 0.5em;text-align:left}"
    "code{background:#f3f3f3;padding:0 0.15em}"
    "pre{background:#f3f3f3;padding:0.5em;overflow-x:auto}"
    "pre code{padding:0}"
    ".note{color:#555;font-size:0.9em}";

// The text of an HTML fragment: tags dropped, entities kept as written.
std::string plain_text(std::string_view html) {
  std::string out;
  bool in_tag = false;
  for (char c : html) {
    if (c == '<') {
      in_tag = true;
    } else if (c == '>') {
      in_tag = false;
    } else if (!in_tag) {
      out += c;
    }
  }
  return out;
}

// md4c writes headings as <hN> with no attribute; each gets GitHub's id, a
// repeated one "-1", "-2" as GitHub numbers them.
std::string add_heading_ids(const std::string& html) {
  std::string out;
  std::map<std::string, int> seen;
  std::size_t pos = 0;
  while (true) {
    std::size_t open = html.find("<h", pos);
    while (open != std::string::npos && !(open + 3 < html.size() && html[open + 2] >= '1' &&
                                          html[open + 2] <= '6' && html[open + 3] == '>')) {
      open = html.find("<h", open + 2);
    }
    if (open == std::string::npos) break;
    const std::string close = fmt::format("</h{}>", html[open + 2]);
    const std::size_t end = html.find(close, open);
    if (end == std::string::npos) break;
    const std::string_view inner(html.data() + open + 4, end - open - 4);
    std::string id = heading_id(plain_text(inner));
    const int n = seen[id]++;
    if (n > 0) id += fmt::format("-{}", n);
    out.append(html, pos, open - pos);
    out += fmt::format("<h{} id=\"{}\">", html[open + 2], id);
    pos = open + 4;
  }
  out.append(html, pos, std::string::npos);
  return out;
}

bool stays_a_link(std::string_view href) {
  return href.starts_with('#') || href.find("://") != std::string_view::npos ||
         href.starts_with("mailto:");
}

// A link relative to docs/ names a repository file the results folder does
// not hold: its text stays, followed by the path unless the text names it.
std::string unlink_repository_files(const std::string& html) {
  std::string out;
  std::size_t pos = 0;
  constexpr std::string_view kOpen = "<a href=\"";
  while (true) {
    const std::size_t open = html.find(kOpen, pos);
    if (open == std::string::npos) break;
    const std::size_t href_end = html.find('"', open + kOpen.size());
    const std::size_t tag_end = html.find('>', href_end);
    const std::size_t close = html.find("</a>", tag_end);
    if (href_end == std::string::npos || tag_end == std::string::npos ||
        close == std::string::npos) {
      break;
    }
    const std::string href = html.substr(open + kOpen.size(), href_end - open - kOpen.size());
    if (stays_a_link(href)) {
      out.append(html, pos, close + 4 - pos);
      pos = close + 4;
      continue;
    }
    const std::string file = href.substr(0, href.find('#'));
    const std::string path =
        (std::filesystem::path("docs") / file).lexically_normal().generic_string();
    const std::string inner = html.substr(tag_end + 1, close - tag_end - 1);
    out.append(html, pos, open - pos);
    out += inner;
    const std::string text = plain_text(inner);
    // A folder's link whose text names files inside it ("scenarios/*.toml").
    const bool names_path = text == path || (file.ends_with('/') && text.starts_with(path));
    if (!names_path) {
      out += fmt::format(" (<code>{}</code> in the repository)", path);
    }
    pos = close + 4;
  }
  out.append(html, pos, std::string::npos);
  return out;
}

void append_output(const MD_CHAR* text, MD_SIZE size, void* userdata) {
  static_cast<std::string*>(userdata)->append(text, size);
}

}  // namespace

std::string heading_id(std::string_view text) {
  std::string id;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c == '&') {
      // An entity md4c wrote stands for punctuation (&amp; &lt; &quot; ...).
      const std::size_t semi = text.find(';', i);
      if (semi != std::string_view::npos) i = semi;
    } else if (c == ' ') {
      id += '-';
    } else if (std::isalnum(c) || c == '-' || c == '_' || c >= 0x80) {
      id += static_cast<char>(std::tolower(c));
    }
  }
  return id;
}

std::string model_html(std::string_view markdown, std::string_view commit) {
  std::string body;
  if (md_html(markdown.data(), static_cast<MD_SIZE>(markdown.size()), append_output, &body,
              MD_DIALECT_GITHUB, 0) != 0) {
    throw std::runtime_error("model.html: md4c could not render docs/model.md");
  }
  return fmt::format(
      "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
      "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
      "<title>The model's specification (docs/model.md)</title>\n<style>{}</style>\n"
      "</head>\n<body>\n<p class=\"note\">docs/model.md of modalbench commit {}, beside the "
      "report that cites it (model.md is the same text as Markdown). Paths in code such as "
      "<code>core/model.cc</code> name files of the modalbench repository at that commit, not "
      "of this folder.</p>\n{}</body>\n</html>\n",
      kStyle, commit, unlink_repository_files(add_heading_ids(body)));
}

}  // namespace modalbench::report
