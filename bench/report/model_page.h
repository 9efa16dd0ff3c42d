// model.html of the report folder: docs/model.md rendered as a page a
// browser opens, its links made to work from a results folder.
#pragma once

#include <string>
#include <string_view>

namespace modalbench::report {

/// `markdown` (GitHub's dialect, tables included) as a self-contained HTML
/// page: headings carry GitHub's ids so links to #anchors land, and a link to
/// another file of the repository (relative to docs/) becomes its text and the
/// file's repository path, since that file is not in the results folder.
/// `commit` names the modalbench commit the paths refer to.
std::string model_html(std::string_view markdown, std::string_view commit);

/// GitHub's id for a heading of text `text`: lower case, spaces to '-',
/// characters other than letters, digits, '-' and '_' dropped.
std::string heading_id(std::string_view text);

}  // namespace modalbench::report
