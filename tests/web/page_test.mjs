// The page in a real browser: Debian's chromium, headless, driven by puppeteer-core (nothing
// downloaded), against the real bluedart-server on 127.0.0.1 (ephemeral port). Uploads a mesh
// through the file input, waits for the job, checks that the canvas drew the three class
// colours, that the spectrum figure and figures are there, that the glb download passes the
// Khronos validator, that a bad upload shows the API's own message, that a server requiring a
// bearer token works with the page's token field (and refuses without it), that a textured glTF
// (a quad the test builds) is drawn in its texture's colours with a working switch back to the
// classes, that an output=mesh job draws the remesh's edges as a wireframe with a switch back
// to the input and offers the mesh downloads (the glb through the validator), and that no
// request left the test servers. Saves screenshots in --out
// (page_duck.png, with --shared, is docs/page.png).
//
// usage: node page_test.mjs --server BIN --validator DIR --out DIR [--shared DIR]
//   --shared: ../shared/data, for the glb, PLY and Draco uploads (skipped when absent)
//   exit 0 pass, 1 fail, 77 skip (no chromium installed)
import { spawn, execFileSync } from 'node:child_process';
import { existsSync, mkdirSync, mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { deflateSync } from 'node:zlib';
import { basename, join } from 'node:path';
import puppeteer from 'puppeteer-core';

const kChromium = '/usr/bin/chromium';
const kClassColours = { smooth: [0x1f, 0x77, 0xb4], sharp: [0xff, 0x7f, 0x0e], corner: [0xd6, 0x27, 0x28] };
// The page's colour of the remesh's edges (app.js kWireColour).
const kWireColours = { wire: [0x2c, 0xa0, 0x2c] };

const args = {};
for (let i = 2; i < process.argv.length; i += 2) args[process.argv[i].replace(/^--/, '')] = process.argv[i + 1];
if (!args.server || !args.validator || !args.out) {
  console.error('usage: node page_test.mjs --server BIN --validator DIR --out DIR');
  process.exit(2);
}
if (!existsSync(kChromium)) {
  console.log(`SKIP: ${kChromium} is not installed (scripts/install-deps.sh installs chromium)`);
  process.exit(77);
}
mkdirSync(args.out, { recursive: true });

const failures = [];
function check(condition, message) {
  console.log(`${condition ? 'ok  ' : 'FAIL'} ${message}`);
  if (!condition) failures.push(message);
}

// A cube whose faces are 6x6 grids, as OBJ: flat faces (smooth), 12 creases (sharp), 8 corners.
function gridCubeObj(cells = 6) {
  const vertices = [];
  const faces = [];
  const index = new Map();
  const vertex = (x, y, z) => {
    const key = `${x},${y},${z}`;
    if (!index.has(key)) { vertices.push([x, y, z]); index.set(key, vertices.length); }
    return index.get(key);
  };
  for (let axis = 0; axis < 3; ++axis) {
    for (const side of [0, 1]) {
      const at = (u, v) => {
        const p = [0, 0, 0];
        p[axis] = side;
        p[(axis + 1) % 3] = u / cells;
        p[(axis + 2) % 3] = v / cells;
        return vertex(...p);
      };
      for (let u = 0; u < cells; ++u) {
        for (let v = 0; v < cells; ++v) {
          const quad = [at(u, v), at(u + 1, v), at(u + 1, v + 1), at(u, v + 1)];
          if (side === 0) quad.reverse();
          faces.push([quad[0], quad[1], quad[2]], [quad[0], quad[2], quad[3]]);
        }
      }
    }
  }
  return `${vertices.map((p) => `v ${p.join(' ')}`).join('\n')}\n${faces.map((f) => `f ${f.join(' ')}`).join('\n')}\n`;
}

// An RGBA PNG (8-bit, no filter), for the textured quad.
function encodePng(width, height, rgba) {
  const crcTable = Array.from({ length: 256 }, (_, n) => {
    let c = n;
    for (let k = 0; k < 8; ++k) c = c & 1 ? 0xedb88320 ^ (c >>> 1) : c >>> 1;
    return c >>> 0;
  });
  const crc = (bytes) => {
    let c = 0xffffffff;
    for (const b of bytes) c = crcTable[(c ^ b) & 0xff] ^ (c >>> 8);
    return (c ^ 0xffffffff) >>> 0;
  };
  const chunk = (type, data) => {
    const body = Buffer.concat([Buffer.from(type, 'ascii'), data]);
    const length = Buffer.alloc(4); length.writeUInt32BE(data.length);
    const sum = Buffer.alloc(4); sum.writeUInt32BE(crc(body));
    return Buffer.concat([length, body, sum]);
  };
  const rows = [];
  for (let y = 0; y < height; ++y) rows.push(Buffer.from([0]), Buffer.from(rgba.subarray(y * width * 4, (y + 1) * width * 4)));
  const ihdr = Buffer.alloc(13);
  ihdr.writeUInt32BE(width, 0); ihdr.writeUInt32BE(height, 4); ihdr[8] = 8; ihdr[9] = 6;
  return Buffer.concat([Buffer.from([0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a]), chunk('IHDR', ihdr),
                        chunk('IDAT', deflateSync(Buffer.concat(rows))), chunk('IEND', Buffer.alloc(0))]);
}

// Colours of the textured quad's halves (sRGB), far from every class colour.
const kQuadColours = { left: [0x00, 0xff, 0x00], right: [0xff, 0x00, 0xff] };

// The unit square as a GLB: TEXCOORD_0 u = x, one material whose base-colour texture (an
// embedded PNG, NEAREST) is kQuadColours.left on the left half and .right on the right half.
function texturedQuadGlb() {
  const texels = 8;
  const rgba = new Uint8Array(texels * texels * 4);
  for (let y = 0; y < texels; ++y) {
    for (let x = 0; x < texels; ++x) rgba.set([...(x < texels / 2 ? kQuadColours.left : kQuadColours.right), 255], (y * texels + x) * 4);
  }
  const png = encodePng(texels, texels, rgba);
  const geometry = Buffer.alloc(48 + 32 + 12);
  [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]].forEach(([x, y, z], i) => {
    geometry.writeFloatLE(x, 12 * i); geometry.writeFloatLE(y, 12 * i + 4); geometry.writeFloatLE(z, 12 * i + 8);
    geometry.writeFloatLE(x, 48 + 8 * i); geometry.writeFloatLE(1 - y, 48 + 8 * i + 4);
  });
  [0, 1, 2, 0, 2, 3].forEach((index, i) => geometry.writeUInt16LE(index, 80 + 2 * i));
  const pad = (buffer, fill) => Buffer.concat([buffer, Buffer.alloc((4 - (buffer.length % 4)) % 4, fill)]);
  const bin = pad(Buffer.concat([geometry, png]), 0);
  const json = pad(Buffer.from(JSON.stringify({
    asset: { version: '2.0' }, scene: 0, scenes: [{ nodes: [0] }], nodes: [{ mesh: 0 }],
    meshes: [{ primitives: [{ attributes: { POSITION: 0, TEXCOORD_0: 1 }, indices: 2, material: 0 }] }],
    materials: [{ pbrMetallicRoughness: { baseColorTexture: { index: 0 } } }],
    textures: [{ source: 0, sampler: 0 }], samplers: [{ magFilter: 9728, minFilter: 9728, wrapS: 33071, wrapT: 33071 }],
    images: [{ bufferView: 3, mimeType: 'image/png' }], buffers: [{ byteLength: bin.length }],
    bufferViews: [{ buffer: 0, byteOffset: 0, byteLength: 48 }, { buffer: 0, byteOffset: 48, byteLength: 32 },
                  { buffer: 0, byteOffset: 80, byteLength: 12 }, { buffer: 0, byteOffset: 92, byteLength: png.length }],
    accessors: [{ bufferView: 0, componentType: 5126, count: 4, type: 'VEC3', min: [0, 0, 0], max: [1, 1, 0] },
                { bufferView: 1, componentType: 5126, count: 4, type: 'VEC2' },
                { bufferView: 2, componentType: 5123, count: 6, type: 'SCALAR' }],
  })), 0x20);
  const header = Buffer.alloc(12);
  header.write('glTF', 0, 'ascii'); header.writeUInt32LE(2, 4); header.writeUInt32LE(12 + 8 + json.length + 8 + bin.length, 8);
  const chunkHeader = (length, type) => { const b = Buffer.alloc(8); b.writeUInt32LE(length, 0); b.writeUInt32LE(type, 4); return b; };
  return Buffer.concat([header, chunkHeader(json.length, 0x4e4f534a), json, chunkHeader(bin.length, 0x004e4942), bin]);
}

// The Khronos validator's verdict on a file: [passed, first line of its report].
function validate(path) {
  try {
    const report = execFileSync('node', [join(args.validator, 'validate.mjs'), path], { encoding: 'utf8' });
    return [true, report.trim().split('\n')[0]];
  } catch (error) {
    return [false, `${error.stdout || ''}${error.message}`.trim().split('\n')[0]];
  }
}

function startServer(extra = []) {
  return new Promise((resolve, reject) => {
    const child = spawn(args.server, ['--host', '127.0.0.1', '--port', '0', '--access-log', 'false', ...extra],
                        { stdio: ['ignore', 'ignore', 'pipe'] });
    let text = '';
    const timer = setTimeout(() => reject(new Error(`no 'listening on' from the server: ${text}`)), 20000);
    child.stderr.on('data', (chunk) => {
      text += chunk;
      const match = /listening on 127\.0\.0\.1:(\d+)/.exec(text);
      if (match) { clearTimeout(timer); resolve({ child, port: Number(match[1]) }); }
    });
    child.on('exit', (code) => reject(new Error(`the server exited (${code}): ${text}`)));
  });
}

// Pixels of the page's WebGL canvas near each class colour (the canvas keeps its buffer).
async function classPixels(page, colours = kClassColours) {
  return page.evaluate((colours) => {
    const source = document.getElementById('view');
    const copy = document.createElement('canvas');
    copy.width = source.width;
    copy.height = source.height;
    const context = copy.getContext('2d');
    context.drawImage(source, 0, 0);
    const data = context.getImageData(0, 0, copy.width, copy.height).data;
    const counts = Object.fromEntries(Object.keys(colours).map((name) => [name, 0]));
    for (let i = 0; i < data.length; i += 4) {
      for (const [name, [r, g, b]] of Object.entries(colours)) {
        if (Math.abs(data[i] - r) + Math.abs(data[i + 1] - g) + Math.abs(data[i + 2] - b) < 40) counts[name]++;
      }
    }
    return counts;
  }, colours);
}

async function submitAndWait(page, path, samples) {
  const input = await page.$('#mesh-file');
  await input.uploadFile(path);
  await page.$eval('#samples', (element, value) => { element.value = value; }, String(samples));
  await page.click('#submit');
  await page.waitForFunction(() => document.body.dataset.state === 'done' || document.body.dataset.state === 'error',
                             { timeout: 120000, polling: 200 });
  return page.evaluate(() => document.body.dataset.state);
}

const work = mkdtempSync(join(tmpdir(), 'bluedart_page_test_'));
const userData = join(work, 'chromium-profile');
let server;
let secured;
let browser;
try {
  server = await startServer();
  const base = `http://127.0.0.1:${server.port}`;
  const meshPath = join(work, 'grid_cube.obj');
  writeFileSync(meshPath, gridCubeObj());
  console.log(`server ${base}, mesh ${meshPath}`);

  browser = await puppeteer.launch({
    executablePath: kChromium,
    headless: true,
    userDataDir: userData,
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--no-first-run', '--disable-background-networking',
           '--disable-component-update', '--disable-sync', '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
           `--user-data-dir=${userData}`],
  });
  const page = await browser.newPage();
  await page.setViewport({ width: 1280, height: 1400 });
  const foreign = [];
  const consoleErrors = [];
  page.on('request', (request) => {
    const url = request.url();
    if (!url.startsWith('http://127.0.0.1:') && !url.startsWith('blob:') && !url.startsWith('data:')) foreign.push(url);
  });
  page.on('console', (message) => { if (message.type() === 'error') consoleErrors.push(message.text()); });
  page.on('pageerror', (error) => consoleErrors.push(error.message));

  const response = await page.goto(`${base}/`, { waitUntil: 'networkidle0' });
  check(response.status() === 200, 'GET / answers 200');
  const policy = response.headers()['content-security-policy'] || '';
  check(/default-src 'none'/.test(policy) && /script-src 'self'/.test(policy) && /connect-src 'self'/.test(policy),
        `the page has a Content-Security-Policy that allows only this server (${policy})`);
  check(await page.evaluate(() => document.body.dataset.state === 'ready'), 'the page script ran');

  // A real upload through the file input.
  await page.$eval('#runs', (element) => { element.value = '2'; });
  const state = await submitAndWait(page, meshPath, 1500);
  const errorText = await page.$eval('#error', (element) => (element.hidden ? '' : element.textContent));
  check(state === 'done', `the job succeeded and the page showed it ${errorText ? `(error: ${errorText})` : ''}`);
  const shot = join(args.out, 'page.png');
  await page.screenshot({ path: shot, fullPage: true });
  console.log(`screenshot ${shot}`);

  const pixels = await classPixels(page);
  check(pixels.smooth > 300 && pixels.sharp > 50 && pixels.corner > 20,
        `the canvas drew points of every class colour (pixels: ${JSON.stringify(pixels)})`);
  const counts = await page.evaluate(() => ['smooth', 'sharp', 'corner'].map((name) => Number(document.getElementById(`count-${name}`).textContent)));
  check(counts[2] === 8 && counts[1] > 0 && counts[0] > 0, `the legend counts the classes (${counts.join(' / ')}; a cube has 8 corners)`);

  const image = await page.$eval('#spectrum-svg', (element) => ({ complete: element.complete, width: element.naturalWidth, hidden: element.closest('[hidden]') !== null }));
  check(image.complete && image.width > 0 && !image.hidden, `the spectrum figure is shown (${image.width} px wide)`);
  const job = await page.evaluate(() => document.body.dataset.job);
  const svg = await (await fetch(`${base}/v1/jobs/${job}/spectrum.svg`)).text();
  check(['Power spectrum', 'Radially averaged power spectrum', 'Anisotropy'].every((title) => svg.includes(title)),
        'spectrum.svg has the three panels of the CLI figure');
  const figures = await page.$$eval('#spectrum-figures tr', (rows) => rows.map((row) => row.textContent));
  check(figures.some((row) => row.startsWith('rho')) && figures.length >= 5, `the spectrum figures are listed (${figures.length} rows)`);
  const note = await page.$eval('#view-note', (element) => element.textContent);
  check(!note.includes('not shown'), `the input OBJ is shaded under the points ("${note}")`);
  const runRows = await page.$$eval('#run-figures tr', (rows) => rows.length);
  check(runRows >= 8, `the run figures are listed (${runRows} rows)`);

  // The glb download link's bytes through the Khronos validator.
  const href = await page.$eval('#download-glb', (element) => element.href);
  const glb = Buffer.from(await (await fetch(href)).arrayBuffer());
  const glbPath = join(args.out, 'page_download.glb');
  writeFileSync(glbPath, glb);
  let report = '';
  let valid = false;
  try {
    report = execFileSync('node', [join(args.validator, 'validate.mjs'), glbPath], { encoding: 'utf8' });
    valid = true;
  } catch (error) {
    report = `${error.stdout || ''}${error.message}`;
  }
  check(valid && glb.subarray(0, 4).toString() === 'glTF', `the glb download link gives a valid glTF (${report.trim().split('\n')[0]})`);
  for (const format of ['ply', 'drc']) {
    const link = await page.$eval(`#download-${format}`, (element) => element.href);
    const answer = await fetch(link);
    check(answer.ok && (await answer.arrayBuffer()).byteLength > 0, `the ${format} download link answers ${answer.status}`);
  }

  // Shared meshes, when present: a glb and a binary PLY are read by the page too (shaded),
  // a Draco file is sampled and drawn without the mesh.
  if (args.shared && existsSync(join(args.shared, 'meshes/block.glb'))) {
    await page.$eval('#spectrum', (element) => { element.checked = false; });
    for (const [name, shaded] of [['block.glb', true], ['bun_zipper.ply', true], ['block.drc', false]]) {
      const sharedState = await submitAndWait(page, join(args.shared, 'meshes', name), 800);
      const sharedNote = await page.$eval('#view-note', (element) => element.textContent);
      // One material of one colour is drawn by class first (the page's rule); a mesh whose
      // points differ in colour is drawn by them first: count the classes either way.
      if (await page.$eval('#by-colour', (element) => element.checked)) await page.click('#by-colour');
      const sharedPixels = await classPixels(page);
      check(sharedState === 'done' && sharedPixels.smooth > 100 && sharedNote.includes('not shown') !== shaded,
            `${name}: sampled and drawn, input mesh ${shaded ? 'shaded' : 'not read by the page'} ("${sharedNote}")`);
      await page.screenshot({ path: join(args.out, `page_${name.replace('.', '_')}.png`), fullPage: true });
    }
  } else {
    console.log('skip shared meshes: --shared DIR/meshes/block.glb absent');
  }

  // A textured glTF: the points carry the texture's colours (attributes=auto), the page draws
  // them by those colours with a switch back to the classes, and the downloads say so.
  const quadPath = join(work, 'textured_quad.glb');
  writeFileSync(quadPath, texturedQuadGlb());
  await page.$eval('#spectrum', (element) => { element.checked = false; });
  const quadState = await submitAndWait(page, quadPath, 3000);
  const quadError = await page.$eval('#error', (element) => (element.hidden ? '' : element.textContent));
  check(quadState === 'done', `the textured quad was sampled ${quadError ? `(error: ${quadError})` : ''}`);
  const switchShown = await page.$eval('#colour-switch', (element) => !element.hidden);
  const coloured = await page.evaluate(() => document.body.dataset.colouring);
  check(switchShown && coloured === 'colour', `coloured points show the colour switch, on (${switchShown}, ${coloured})`);
  const byColour = await classPixels(page, kQuadColours);
  const byColourClasses = await classPixels(page);
  check(byColour.left > 300 && byColour.right > 300 && byColourClasses.smooth < byColour.left / 10,
        `the points are drawn in the texture's colours, sRGB as stored (pixels: ${JSON.stringify(byColour)}, class colours ${JSON.stringify(byColourClasses)})`);
  await page.screenshot({ path: join(args.out, 'page_colours.png'), fullPage: true });
  if (switchShown) {  // else the check above failed: nothing to click
    await page.click('#by-colour');
    const byClass = await classPixels(page);
    const byClassQuad = await classPixels(page, kQuadColours);
    check(await page.evaluate(() => document.body.dataset.colouring) === 'class' && byClass.smooth > 300 &&
          byClassQuad.left < byClass.smooth / 10 && byClassQuad.right < byClass.smooth / 10,
          `the switch colours them by class again (pixels: ${JSON.stringify(byClass)}, texture colours ${JSON.stringify(byClassQuad)})`);
    await page.click('#by-colour');
    const again = await classPixels(page, kQuadColours);
    check(again.left > 300 && again.right > 300, `and back by colour (pixels: ${JSON.stringify(again)})`);
  }
  const carry = await page.$eval('#downloads-carry', (element) => element.textContent);
  check(carry.includes('color') && carry.includes('uv'), `the downloads say what the points carry ("${carry}")`);
  const quadJob = await page.evaluate(() => document.body.dataset.job);
  const quadGlb = Buffer.from(await (await fetch(`${base}/v1/jobs/${quadJob}/points?format=glb`)).arrayBuffer());
  const quadGlbPath = join(args.out, 'page_textured_download.glb');
  writeFileSync(quadGlbPath, quadGlb);
  let quadValid = false;
  let quadReport = '';
  try {
    quadReport = execFileSync('node', [join(args.validator, 'validate.mjs'), quadGlbPath], { encoding: 'utf8' });
    quadValid = true;
  } catch (error) {
    quadReport = `${error.stdout || ''}${error.message}`;
  }
  check(quadValid, `the coloured glb download is a valid glTF (${quadReport.trim().split('\n')[0]})`);
  // attributes=none from the select: no colours, no switch.
  await page.select('#attributes', 'none');
  const plainState = await submitAndWait(page, quadPath, 500);
  const plainSwitch = await page.$eval('#colour-switch', (element) => !element.hidden);
  const plainCarry = await page.$eval('#downloads-carry', (element) => element.textContent);
  check(plainState === 'done' && !plainSwitch && !plainCarry.includes('color'),
        `attributes none: no colours, no switch ("${plainCarry}")`);
  await page.select('#attributes', 'auto');
  if (args.shared && existsSync(join(args.shared, 'gltf/Duck/glTF-Binary/Duck.glb'))) {
    // The figure of the README (docs/page.png): a textured model by its colours, with the spectrum.
    await page.$eval('#spectrum', (element) => { element.checked = true; });
    const duckState = await submitAndWait(page, join(args.shared, 'gltf/Duck/glTF-Binary/Duck.glb'), 8000);
    const duckColoured = await page.evaluate(() => document.body.dataset.colouring);
    check(duckState === 'done' && duckColoured === 'colour', `the Khronos Duck is drawn by its texture's colours (${duckState}, ${duckColoured})`);
    await page.screenshot({ path: join(args.out, 'page_duck.png'), fullPage: true });
    await page.$eval('#spectrum', (element) => { element.checked = false; });
  }

  // output=mesh: the remesh's edges are drawn over its surface, a switch goes back to the input
  // mesh, and the mesh downloads are offered.
  await page.select('#output', 'mesh');
  await page.$eval('#spectrum', (element) => { element.checked = false; });
  const meshState = await submitAndWait(page, meshPath, 600);
  const meshError = await page.$eval('#error', (element) => (element.hidden ? '' : element.textContent));
  check(meshState === 'done', `the output=mesh job succeeded ${meshError ? `(error: ${meshError})` : ''}`);
  const wireShown = await page.$eval('#wireframe-switch', (element) => !element.hidden);
  const wireOn = await page.evaluate(() => document.body.dataset.wireframe);
  const wirePixels = await classPixels(page, kWireColours);
  const wireClasses = await classPixels(page);
  check(wireShown && wireOn === 'on' && wirePixels.wire > 1500 && wireClasses.smooth > 300 && wireClasses.corner > 20,
        `the remesh is drawn as a wireframe with the points (switch ${wireShown}, ${wireOn}; edge pixels ${wirePixels.wire}, class pixels ${JSON.stringify(wireClasses)})`);
  await page.screenshot({ path: join(args.out, 'page_mesh.png'), fullPage: true });
  if (wireShown) {
    await page.click('#show-wireframe');
    const offPixels = await classPixels(page, kWireColours);
    check(await page.evaluate(() => document.body.dataset.wireframe) === 'off' && offPixels.wire < wirePixels.wire / 10,
          `the switch hides the wireframe and shows the input (edge pixels ${offPixels.wire})`);
    await page.click('#show-wireframe');
    const againPixels = await classPixels(page, kWireColours);
    check(againPixels.wire > wirePixels.wire / 2, `and shows it again (edge pixels ${againPixels.wire})`);
  }
  const meshRows = await page.$$eval('#run-figures tr', (rows) => rows.map((row) => row.textContent));
  check(meshRows.some((row) => row.startsWith('mesh') && row.includes('triangles')) && meshRows.some((row) => row.startsWith('Hausdorff')),
        `the remesh report is listed (${meshRows.filter((row) => /^(mesh|angles|Hausdorff)/.test(row)).join(' | ')})`);
  const meshLinksShown = await page.$eval('#mesh-downloads', (element) => !element.hidden);
  check(meshLinksShown, 'the mesh downloads are offered');
  const meshGlbHref = await page.$eval('#download-mesh-glb', (element) => element.href);
  const meshGlb = Buffer.from(await (await fetch(meshGlbHref)).arrayBuffer());
  const meshGlbPath = join(args.out, 'page_mesh_download.glb');
  writeFileSync(meshGlbPath, meshGlb);
  const [meshValid, meshReport] = validate(meshGlbPath);
  check(meshValid && meshGlb.subarray(0, 4).toString() === 'glTF', `the mesh glb download is a valid glTF (${meshReport})`);
  for (const format of ['ply', 'obj', 'off']) {
    const link = await page.$eval(`#download-mesh-${format}`, (element) => element.href);
    const answer = await fetch(link);
    check(answer.ok && (await answer.arrayBuffer()).byteLength > 0, `the mesh ${format} download link answers ${answer.status}`);
  }
  await page.select('#output', 'points');
  const pointsAgain = await submitAndWait(page, meshPath, 500);
  const wireAfter = await page.$eval('#wireframe-switch', (element) => !element.hidden);
  const meshLinksAfter = await page.$eval('#mesh-downloads', (element) => !element.hidden);
  check(pointsAgain === 'done' && !wireAfter && !meshLinksAfter && (await classPixels(page, kWireColours)).wire < 100,
        'a points job afterwards shows no wireframe and no mesh downloads');

  // A bad upload: the page shows the API's own message.
  const badPath = join(work, 'broken.obj');
  const badBytes = 'v 0 0 0\nv 1 0 0\nf 1 2 7\n';
  writeFileSync(badPath, badBytes);
  const direct = await (await fetch(`${base}/v1/jobs?samples=10`, { method: 'POST', body: badBytes })).json();
  const badState = await submitAndWait(page, badPath, 10);
  const shown = await page.$eval('#error', (element) => element.textContent);
  check(badState === 'error' && direct.error && shown.includes(direct.error.message),
        `a bad upload shows the API's message ("${shown}")`);
  const stale = await page.evaluate(() => ['result', 'progress-panel'].filter((id) => getComputedStyle(document.getElementById(id)).display !== 'none'));
  check(stale.length === 0, `the previous result is not shown beside the error (${stale.join(', ') || 'none shown'})`);
  await page.screenshot({ path: join(args.out, 'page_error.png'), fullPage: true });

  // A server that requires a bearer token: without it the page shows the 401 message, with it
  // the job runs and is drawn.
  const tokenFile = join(work, 'tokens.txt');
  writeFileSync(tokenFile, 'page-test-token-5f2c\n');
  secured = await startServer(['--auth-token-file', tokenFile]);
  const securedBase = `http://127.0.0.1:${secured.port}`;
  await page.goto(`${securedBase}/`, { waitUntil: 'networkidle0' });
  await page.$eval('#spectrum', (element) => { element.checked = false; });
  const refused = await (await fetch(`${securedBase}/v1/jobs?samples=10`, { method: 'POST', body: gridCubeObj() })).json();
  const noToken = await submitAndWait(page, meshPath, 500);
  const refusal = await page.$eval('#error', (element) => element.textContent);
  check(noToken === 'error' && refused.error && refusal.includes(refused.error.message) && refusal.includes('401'),
        `without the token the page shows the API's 401 message ("${refusal}")`);
  await page.type('#token', 'page-test-token-5f2c');
  const withToken = await submitAndWait(page, meshPath, 500);
  const tokenPixels = await classPixels(page);
  check(withToken === 'done' && tokenPixels.smooth > 100 && tokenPixels.corner > 20,
        `with the token the job runs and is drawn (pixels: ${JSON.stringify(tokenPixels)})`);

  check(foreign.length === 0, `no request left this server (${foreign.length} did: ${foreign.slice(0, 3).join(' ')})`);
  const unexpected = consoleErrors.filter((text) => !/status of (401|422)/.test(text));
  check(unexpected.length === 0, `no script or console error (${unexpected.slice(0, 3).join(' | ')})`);
} catch (error) {
  failures.push(error.stack || String(error));
  console.log(`FAIL ${error.stack || error}`);
} finally {
  if (browser) await browser.close().catch(() => {});
  if (server) server.child.kill('SIGKILL');
  if (secured) secured.child.kill('SIGKILL');
  rmSync(work, { recursive: true, force: true });
}
console.log(failures.length === 0 ? `${basename(process.argv[1])}: all checks passed` : `${failures.length} check(s) failed`);
process.exit(failures.length === 0 ? 0 : 1);
