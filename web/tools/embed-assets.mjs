// Writes a C++ source that holds web assets as string constants, so that the facecap binary
// can write self-contained pages (report.html, viewer.html) wherever it runs.
//   node embed-assets.mjs OUT.cc NAME=FILE [NAME=FILE ...]
// Each NAME becomes `extern const std::string_view NAME;` in namespace facecap::web_assets.
import { readFileSync, writeFileSync, renameSync } from 'node:fs';

const [out, ...pairs] = process.argv.slice(2);
const delimiter = 'facecap_asset';
const chunk = 16000; // Adjacent raw literals, each well inside every compiler's limit.
let source = '// Generated from web/ by web/tools/embed-assets.mjs; do not edit.\n';
source += '#include <string_view>\n\nnamespace facecap::web_assets {\n';
for (const pair of pairs) {
  const [name, file] = pair.split('=');
  const text = readFileSync(file, 'utf8');
  if (text.includes(`)${delimiter}"`)) throw new Error(`${file} contains the raw-string delimiter`);
  source += `extern const std::string_view ${name};\n`;
  source += `const std::string_view ${name} =\n`;
  for (let i = 0; i < text.length; i += chunk) {
    source += `    R"${delimiter}(${text.slice(i, i + chunk)})${delimiter}"\n`;
  }
  if (text.length === 0) source += '    ""\n';
  source += ';\n';
}
source += '}  // namespace facecap::web_assets\n';
writeFileSync(`${out}.partial`, source);
renameSync(`${out}.partial`, out);
