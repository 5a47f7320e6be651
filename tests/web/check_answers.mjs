// Every answer the service tests received (tests/server/answer_log.h wrote them, one JSON line
// each) against the OpenAPI document the server serves: the operation and status must be
// documented, the Content-Type among the documented ones, and a JSON body valid against its
// schema (ajv, JSON Schema 2020-12 as OpenAPI 3.1 uses). Answers to paths no route has
// (404) and to undocumented methods (405) must be the error document.
//
// usage: node check_answers.mjs --openapi openapi.json --log DIR
import { readdirSync, readFileSync } from 'node:fs';
import { join } from 'node:path';
import Ajv2020 from 'ajv/dist/2020.js';
import addFormats from 'ajv-formats';

const args = {};
for (let i = 2; i < process.argv.length; i += 2) args[process.argv[i].replace(/^--/, '')] = process.argv[i + 1];
if (!args.openapi || !args.log) {
  console.error('usage: node check_answers.mjs --openapi openapi.json --log DIR');
  process.exit(2);
}
const doc = JSON.parse(readFileSync(args.openapi, 'utf8'));
const ajv = new Ajv2020({ strict: false, allErrors: true });
addFormats(ajv);
ajv.addSchema(doc, 'api');

const pointer = (...parts) => parts.map((part) => String(part).replace(/~/g, '~0').replace(/\//g, '~1')).join('/');
const validators = new Map();
function validatorFor(ref) {
  if (!validators.has(ref)) validators.set(ref, ajv.compile({ $ref: ref }));
  return validators.get(ref);
}

// OpenAPI reference objects (responses) resolved by hand; schemas are ajv's job.
function resolve(object) {
  let ref = null;
  while (object && object.$ref) {
    ref = object.$ref;
    object = ref.slice(2).split('/').reduce((node, key) => node[key.replace(/~1/g, '/').replace(/~0/g, '~')], doc);
  }
  return { object, ref };
}

const templates = Object.keys(doc.paths).map((template) => ({
  template,
  pattern: new RegExp(`^${template.replace(/[.*+?^$()|[\]\\]/g, '\\$&').replace(/\{[^}]+\}/g, '[^/]+')}$`),
}));
const errorBody = validatorFor('api#/components/schemas/ErrorBody');

const failures = [];
const covered = new Set();
let answers = 0;
let bodies = 0;
for (const file of readdirSync(args.log).filter((name) => name.endsWith('.jsonl'))) {
  for (const line of readFileSync(join(args.log, file), 'utf8').split('\n')) {
    if (!line.trim()) continue;
    const answer = JSON.parse(line);
    ++answers;
    const what = `${answer.method} ${answer.path} -> ${answer.status}`;
    const type = (answer.content_type || '').split(';')[0].trim();
    const json = type === 'application/json' && answer.body !== '';
    let body;
    if (json) {
      try { body = JSON.parse(answer.body); } catch (error) { failures.push(`${what}: body is not JSON (${error.message})`); continue; }
      ++bodies;
    }
    const route = templates.find(({ pattern }) => pattern.test(answer.path));
    const method = answer.method === 'HEAD' ? 'get' : answer.method.toLowerCase();
    const operation = route && doc.paths[route.template][method];
    if (!operation) {
      // No route (404) or no such method here (405): the error document.
      const expected = route ? 405 : 404;
      if (answer.status !== expected && answer.status !== 400 && answer.status !== 413) {
        failures.push(`${what}: ${route ? 'method not documented' : 'path not documented'}, yet not ${expected}`);
      } else if (json && !errorBody(body)) {
        failures.push(`${what}: not the error document: ${ajv.errorsText(errorBody.errors)}`);
      }
      continue;
    }
    const response = operation.responses[String(answer.status)];
    if (!response) {
      failures.push(`${what}: status ${answer.status} is not documented for ${method.toUpperCase()} ${route.template}`);
      continue;
    }
    const { object, ref } = resolve(response);
    const content = object.content || {};
    if (type && !(type in content) && !(answer.method === 'HEAD')) {
      failures.push(`${what}: Content-Type ${type} is not documented (${Object.keys(content).join(', ') || 'none'})`);
      continue;
    }
    if (!json) continue;
    const base = ref ? `api#${ref.slice(1)}` : `api#/${pointer('paths', route.template, method, 'responses', answer.status)}`;
    const validate = validatorFor(`${base}/${pointer('content', 'application/json', 'schema')}`);
    if (!validate(body)) {
      failures.push(`${what}: ${ajv.errorsText(validate.errors)}\n    body: ${answer.body.slice(0, 300)}`);
      continue;
    }
    covered.add(`${method.toUpperCase()} ${route.template} ${answer.status}`);
  }
}

const documented = [];
for (const [template, item] of Object.entries(doc.paths)) {
  for (const [method, operation] of Object.entries(item)) {
    if (method === 'parameters') continue;
    for (const [status, response] of Object.entries(operation.responses)) {
      if ('application/json' in (resolve(response).object.content || {})) documented.push(`${method.toUpperCase()} ${template} ${status}`);
    }
  }
}
const missed = documented.filter((key) => !covered.has(key));
console.log(`${answers} answers, ${bodies} JSON bodies checked; ${covered.size} of ${documented.length} documented JSON responses seen`);
if (missed.length > 0) console.log(`not seen in the tests: ${missed.join('; ')}`);
if (bodies === 0) failures.push(`no JSON body in ${args.log}: did the service tests run with BLUEDART_ANSWER_LOG_DIR?`);
for (const failure of failures.slice(0, 50)) console.log(`FAIL ${failure}`);
process.exit(failures.length === 0 ? 0 : 1);
