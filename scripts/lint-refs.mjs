#!/usr/bin/env node
// Checks that the repository stands alone and that what its text points to is
// there. Scans every tracked text file (git ls-files) and reports each problem
// as "file:line: what":
//   - a path outside the repository (the shared folder next to it, an absolute
//     path under the machine's work folder);
//   - a mention of a Markdown file that is not in the repository (the project's
//     first brief is not: cite docs/architecture.md instead);
//   - a repository path (models/springs/system.hpp, tests/models/core/,
//     models/registry.{hpp,cpp}, tests/models/*/test_*.cpp) that names nothing.
//     Accepted: a file or folder of that name; a source file of that name with
//     any extension (cache/store for cache/store.hpp, bench/cache_accuracy for
//     bench/cache_accuracy.cpp); a program the folder's CMakeLists.txt builds
//     (bench/pageturn_load); a path cited with the commit it existed in
//     ("bench/spring_two_grid, on 0c4b91b");
//   - a bare file name in a comment or document (spring_model.cpp) that is the
//     name of no file here (library headers are listed in `external` below);
//   - a built program, build/release/<folder>/<name>, that no CMakeLists.txt of
//     that folder builds;
//   - a section citation (README, "Turn cache"; docs/architecture.md,
//     "Coordinates"; protocol/PROTOCOL.md, "Binary geometry frames") whose file
//     has no such heading;
//   - a Markdown link [text](file.md#anchor) or [text](#anchor) whose file or
//     heading anchor does not exist (anchors as GitHub makes them).
// Usage: node scripts/lint-refs.mjs [files...]   (default: every tracked file)
// Exit status 1 when anything is reported. No npm dependencies.
//
// Left alone on purpose, to keep false positives out: URLs; a path inside a
// longer path ($DIR/tests/data/x, /src/x.js, ../pageturn); placeholders
// (tests/models/<family>/); node_modules; file names in code strings (a test's
// fixtures, files a program creates at run time); this file itself, whose
// patterns name what it looks for. A line holding the marker "lint-refs: allow"
// is skipped: use it only for text that must name such a path.
import { execFileSync } from 'node:child_process';
import { existsSync, readFileSync, statSync } from 'node:fs';
import { dirname, join, normalize, posix } from 'node:path';

const root = execFileSync('git', ['rev-parse', '--show-toplevel'], { encoding: 'utf8' }).trim();
process.chdir(root);

const git = (...args) =>
  execFileSync('git', args, { encoding: 'utf8', maxBuffer: 64 << 20 }).split('\0').filter(Boolean);
const tracked = git('ls-files', '-z');
// Files another engineer has created but not committed yet count as present;
// files git ignores do not (a clone would not have them).
const untracked = git('ls-files', '-z', '--others', '--exclude-standard');
const ignoredOnDisk = new Set(git('ls-files', '-z', '--others', '--ignored', '--exclude-standard')
  .filter((f) => !f.startsWith('build/') && !f.includes('node_modules/')));

const files = new Set([...tracked, ...untracked].filter((f) => existsSync(f)));
const dirs = new Set();
for (const f of files) {
  for (let d = posix.dirname(f); d !== '.'; d = posix.dirname(d)) dirs.add(d);
}
// "bench/cache_accuracy" -> bench/cache_accuracy.cpp exists.
const stems = new Set();
for (const f of files) {
  const m = /^(.*\/[^/.]+)\.[^/]+$/.exec(f);
  if (m) stems.add(m[1]);
}
// Programs a folder's CMakeLists.txt builds: "bench/pageturn_load".
const programs = new Set();
const builtAtTop = new Set();
for (const f of files) {
  if (posix.basename(f) !== 'CMakeLists.txt') continue;
  const dir = posix.dirname(f);
  const text = readFileSync(f, 'utf8');
  for (const m of text.matchAll(/\b(?:add_executable|pageturn_add_\w+)\(\s*([A-Za-z_][\w-]*)/g)) {
    programs.add(dir === '.' ? m[1] : `${dir}/${m[1]}`);
  }
  // A program put at the top of the build tree (build/release/pageturn).
  for (const m of text.matchAll(/set_target_properties\(\s*([\w-]+)[^)]*RUNTIME_OUTPUT_DIRECTORY\s+\$\{PROJECT_BINARY_DIR\}/g)) {
    builtAtTop.add(m[1]);
  }
}
const basenames = new Set([...files].map((f) => posix.basename(f)));
// Bare file names that are not the repository's: library headers and names.
const external = new Set([
  'three.js', 'three.module.js', 'awaitable.hpp', 'asio.hpp', 'beast.hpp', 'json.hpp', 'cholmod.h',
  'benchmark.h', 'gtest.h', 'Controls.js', 'broad_phase.hpp', 'point_edge.hpp', 'test_point_edge.cpp',
  'playwright-core', 'node.js', 'Node.js',
]);
const markdown = [...files].filter((f) => f.endsWith('.md'));
const markdownNames = new Set(markdown.map((f) => posix.basename(f)));

const self = 'scripts/lint-refs.mjs';
const skip = (f) =>
  f === self ||
  f === 'web/package-lock.json' ||
  f.startsWith('tests/data/golden/') ||
  /\.(png|jpe?g|gif|webp|ico|svg|pdf|woff2?|ttf|gz|zip|ptcache)$/i.test(f);

const problems = new Set();
const report = (file, line, message) => problems.add(`${file}:${line}: ${message}`);

// ---- headings and anchors -------------------------------------------------

/** The text of a heading as GitHub shows it: no emphasis, code or link marks. */
function headingText(raw) {
  return raw
    .replace(/\s+#+\s*$/, '')
    .replace(/\[([^\]]*)\]\([^)]*\)/g, '$1')
    .replace(/[`*_]/g, '')
    .trim();
}
/** GitHub's anchor of a heading: lowercase, punctuation dropped, spaces to '-'. */
function anchorOf(text) {
  return text.toLowerCase().replace(/[^\p{L}\p{N}\s_-]/gu, '').replace(/\s/g, '-');
}
const headingCache = new Map();
/** {texts, anchors} of a Markdown file's headings (outside code fences). */
function headings(file) {
  if (headingCache.has(file)) return headingCache.get(file);
  const texts = [];
  const anchors = new Set();
  const seen = new Map();
  let fence = false;
  for (const line of readFileSync(file, 'utf8').split('\n')) {
    if (/^\s*(```|~~~)/.test(line)) fence = !fence;
    if (fence) continue;
    const m = /^#{1,6}\s+(.*)$/.exec(line);
    if (!m) continue;
    const text = headingText(m[1]);
    texts.push(text);
    const base = anchorOf(text);
    const n = seen.get(base) ?? 0;
    seen.set(base, n + 1);
    anchors.add(n ? `${base}-${n}` : base);
  }
  const h = { texts, anchors };
  headingCache.set(file, h);
  return h;
}
/** True when @p cited names a heading of @p file (its text, or its text without
 *  a section number "10. ", compared without case or formatting). */
function hasHeading(file, cited) {
  const want = headingText(cited).toLowerCase();
  return headings(file).texts.some((t) => {
    const have = t.toLowerCase().replace(/^[\d.]+\s+/, '');
    // the whole heading, or its first words ("Binary geometry frames" for
    // "7. Binary geometry frames (server → client)")
    return have === want || (have.startsWith(want) && /^[\s(:,]/.test(have.slice(want.length)));
  });
}

// ---- paths ----------------------------------------------------------------

const tops = [...new Set([...files].filter((f) => f.includes('/')).map((f) => f.split('/')[0]))]
  .filter((d) => !d.startsWith('.') && d !== 'node_modules')
  .concat(['docs']);
const topAlt = [...new Set(tops)].map((d) => d.replace(/[.]/g, '\\.')).join('|');
const topRe = new RegExp(`^(?:${topAlt})/`);
// A path: one of the top folders, then segments of name characters, {a,b}
// alternatives or * globs. Not when it continues a longer path or a word.
const pathRe = new RegExp(
  String.raw`(?<![\w.\/$@~-])(?:${topAlt})\/(?:(?:[\w.*-]|\{[\w.,*-]+\})+\/?)*`,
  'g');

function expandBraces(p) {
  const m = /\{([^{}]*)\}/.exec(p);
  if (!m) return [p];
  return m[1].split(',').flatMap((alt) => expandBraces(p.slice(0, m.index) + alt + p.slice(m.index + m[0].length)));
}
function globMatches(p) {
  const re = new RegExp('^' + p.split('*').map((s) => s.replace(/[.+?^${}()|[\]\\]/g, '\\$&')).join('[^/]*') + '/?$');
  return [...files, ...dirs].some((f) => re.test(f));
}
/** Why @p p names nothing, or null when it names a file, folder or program. */
function pathProblem(p) {
  for (const one of expandBraces(p)) {
    const q = one.replace(/\/$/, '');
    if (q.includes('*')) {
      if (!globMatches(q)) return `no file matches ${one}`;
      continue;
    }
    if (files.has(q) || dirs.has(q) || stems.has(q) || programs.has(q)) continue;
    if (ignoredOnDisk.has(q)) return `${one} exists here but git ignores it (a clone would not have it)`;
    return `no such file or folder: ${one}`;
  }
  return null;
}

// A path cited with the commit it existed in ("bench/x, on 0c4b91b") is a
// reference into the history: accepted when that commit exists.
const commits = new Map();
function citedCommit(rest) {
  const m = /^[^()]{0,40}?\b(?:on|of|at|in)\s+([0-9a-f]{7,40})\b/.exec(rest);
  if (!m) return false;
  if (!commits.has(m[1])) {
    let ok = true;
    try {
      execFileSync('git', ['cat-file', '-e', `${m[1]}^{commit}`], { stdio: 'ignore' });
    } catch {
      ok = false;
    }
    commits.set(m[1], ok);
  }
  return commits.get(m[1]);
}

// ---- the scan -------------------------------------------------------------

const outsideRe = new RegExp(['\\.\\./sh' + 'ared', '/wo' + 'rk/'].join('|'));
const mdNameRe = /(?<![\w-])((?:[\w.-]+\/)*[\w.-]+\.md)(?=[^\w]|$)/g;
const allow = 'lint-refs: ' + 'allow';
const buildRe = /(?<![\w.\/-])build\/(?:release|debug)\/([\w.\/-]*)/g;
const bareRe = /(?<![\w.\/$@~-])([A-Za-z_][\w-]*\.(?:hpp|cpp|mjs|js|sh|cmake))(?![\w\/-])/g;
const hashComments = /(^|\/)(Dockerfile|CMakeLists\.txt|\.gitignore|[^/.]+)$|\.(sh|cmake|ya?ml|conf|py|toml)$/;
/** The comment on @p line (all of it in Markdown; text after //, or a block
 *  comment line, in C++ and JS; after # in scripts and CMake), or "". Bare file
 *  names are checked there only: code strings name files a test creates. */
function commentPart(line, file) {
  if (file.endsWith('.md')) return line;
  if (/\.(c|cc|cpp|hpp|h|js|mjs)$/.test(file)) {
    if (/^\s*(\/\*|\*)/.test(line)) return line;
    const k = line.search(/(?<![:"'\\])\/\//);
    return k < 0 ? '' : line.slice(k);
  }
  if (hashComments.test(file)) {
    const k = line.search(/(^|\s)#/);
    return k < 0 ? '' : line.slice(k);
  }
  return '';
}
const citeRe = /\b(README(?:\.md)?|docs\/architecture\.md|(?:protocol\/)?PROTOCOL\.md|web\/README\.md)(?:'s)?,?\s+(?:section\s+)?["“]([^"”]+)["”]/g;
const citedFile = (name) =>
  name.startsWith('README') ? 'README.md' : name.endsWith('PROTOCOL.md') ? 'protocol/PROTOCOL.md' : name;

function scan(file) {
  let text;
  try {
    if (!statSync(file).isFile()) return;
    text = readFileSync(file, 'utf8');
  } catch {
    return;
  }
  if (text.includes('\0')) return;
  const lines = text.split('\n');
  const isMd = file.endsWith('.md');
  let fence = false;
  lines.forEach((raw, k) => {
    const n = k + 1;
    const line = raw.replace(/\\[ntr]/g, '  ');  // "\nDESIGN.md" in a C string
    if (isMd && /^\s*(```|~~~)/.test(line)) fence = !fence;
    if (line.includes(allow)) return;
    if (outsideRe.test(line)) report(file, n, 'refers to a path outside the repository');
    for (const m of line.matchAll(mdNameRe)) {
      const name = m[1];
      if (/^https?:|\/\//.test(line.slice(Math.max(0, m.index - 60), m.index + name.length)) &&
          /https?:\/\/\S*$/.test(line.slice(0, m.index))) continue;  // part of a URL
      if (topRe.test(name)) continue;  // a repository path: checked below
      if (name === 'DESIGN.md') {
        report(file, n, 'cites DESIGN.md, which is not in the repository (cite docs/architecture.md)');
        continue;
      }
      const resolved = name.includes('/')
        ? [normalize(name), normalize(join(dirname(file), name))].map((x) => x.split('\\').join('/'))
        : null;
      const ok = resolved ? resolved.some((r) => files.has(r)) : markdownNames.has(name);
      if (!ok && !name.startsWith('.')) report(file, n, `mentions ${name}, which is not in the repository`);
    }
    // A bare file name (spring_model.cpp): the name of some file here.
    for (const m of commentPart(line, file).matchAll(bareRe)) {
      const name = m[1];
      if (basenames.has(name) || external.has(name)) continue;
      if (/[a-z][\w+.-]*:\/\/\S*$/i.test(line.slice(0, m.index))) continue;
      report(file, n, `mentions ${name}: no file of that name in the repository`);
    }
    for (const m of line.matchAll(pathRe)) {
      const before = line.slice(0, m.index);
      if (/[a-z][\w+.-]*:\/\/\S*$/i.test(before)) continue;  // inside a URL
      let p = m[0].replace(/[.]+$/, '');
      if (p.includes('node_modules/')) continue;  // installed by scripts/setup, not tracked
      const rest = line.slice(m.index + m[0].length);
      if (/^[<…]/.test(rest) || /^\.\.\./.test(rest)) p = p.replace(/[^/]*$/, '');  // a placeholder follows
      const why = pathProblem(p);
      if (why && !citedCommit(rest)) report(file, n, why);
    }
    // A built program: build/release/bench/bench_fem is what bench/ builds.
    for (const m of line.matchAll(buildRe)) {
      const rel = m[1].replace(/[.]+$/, '').replace(/\/$/, '');
      if (builtAtTop.has(rel) || programs.has(rel) || dirs.has(rel) || rel === '') continue;
      if (citedCommit(line.slice(m.index + m[0].length))) continue;
      report(file, n, `no program is built at build/${m[0].split('/')[1]}/${rel}`);
    }
    if (isMd && !fence) {
      for (const m of line.matchAll(/\]\(([^)\s]+)\)/g)) {
        const target = m[1];
        if (/^[a-z][\w+.-]*:/i.test(target)) continue;  // http:, mailto:
        const [path, anchor] = target.split('#');
        const dest = path ? posix.normalize(posix.join(posix.dirname(file), path)) : file;
        if (path && !files.has(dest) && !dirs.has(dest.replace(/\/$/, ''))) {
          report(file, n, `link to ${target}: no such file ${dest}`);
          continue;
        }
        if (anchor !== undefined && dest.endsWith('.md') && !headings(dest).anchors.has(anchor)) {
          report(file, n, `link to ${target}: ${dest} has no heading with anchor #${anchor}`);
        }
      }
    }
  });
  // Section citations, read with comment markers folded so that a citation may
  // run over two comment lines.
  const joined = [];
  const lineOf = [];
  lines.forEach((line, k) => {
    if (line.includes(allow)) return;
    const body = k === 0 ? line : line.replace(/^\s*(?:\/\/\/?|#|\*|--)?\s*/, ' ');
    for (const ch of body) {
      joined.push(ch);
      lineOf.push(k + 1);
    }
    joined.push(' ');
    lineOf.push(k + 1);
  });
  const flat = joined.join('');
  for (const m of flat.matchAll(citeRe)) {
    const target = citedFile(m[1]);
    if (!files.has(target)) {
      report(file, lineOf[m.index], `cites ${m[1]}, which is not in the repository`);
    } else if (!hasHeading(target, m[2].replace(/\s+/g, ' ').trim())) {
      report(file, lineOf[m.index], `cites ${m[1]}, "${m[2]}": ${target} has no such heading`);
    }
  }
}

const args = process.argv.slice(2);
const scanned = (args.length ? args : tracked).filter((f) => !skip(f));
for (const f of scanned) scan(f);

if (problems.size) {
  for (const p of problems) console.log(p);
  console.log(`lint-refs: ${problems.size} problem${problems.size === 1 ? '' : 's'}`);
  process.exit(1);
}
console.log(`lint-refs: ${scanned.length} files, every reference resolves`);
