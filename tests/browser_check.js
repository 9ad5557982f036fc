// browser_check.js REPORT.html VIEWER.html LIGHT_THETA LIGHT_PHI VIEW_THETA VIEW_PHI SHOT.png
// Opens both pages in headless Chromium (Debian's /usr/bin/chromium, driven
// by the npm package playwright-core), fails on any console error or
// uncaught exception, checks that each page finished drawing
// (window.svbrdfReady), and saves a screenshot of the viewer's canvas at
// the given light and view (degrees), one screen pixel per map pixel.
'use strict';
const path = require('path');
const { chromium } = require('playwright-core');

const [report, viewer, lt, lp, vt, vp, shot] = process.argv.slice(2);

async function open(browser, file, hash, errors) {
    const page = await browser.newPage({ deviceScaleFactor: 1, viewport: { width: 1400, height: 1000 } });
    const name = path.basename(file);
    page.on('console', (m) => { if (m.type() === 'error') errors.push(`${name}: console: ${m.text()}`); });
    page.on('pageerror', (e) => errors.push(`${name}: exception: ${e.message}`));
    await page.goto('file://' + path.resolve(file) + hash);
    try {
        await page.waitForFunction(() => window.svbrdfReady === true, null, { timeout: 60000 });
        console.log(`${name}: drawn`);
    } catch (e) {
        errors.push(`${name}: never finished drawing (window.svbrdfReady not set)`);
    }
    return page;
}

(async () => {
    const errors = [];
    const browser = await chromium.launch({
        executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
        args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--ignore-gpu-blocklist'],
    });
    try {
        const r = await open(browser, report, '', errors);
        const figures = await r.locator('figure').count();
        const polars = await r.locator('#polars svg').count();
        console.log(`report.html: ${figures} figures, ${polars} polar plots`);
        if (polars === 0) errors.push('report.html: no polar plot');
        const v = await open(browser, viewer, `#light=${lt},${lp}&view=${vt},${vp}&bare`, errors);
        await v.locator('#view').screenshot({ path: shot });
        console.log(`viewer.html: screenshot ${shot}`);
    } finally {
        await browser.close();
    }
    for (const e of errors) console.log('ERROR ' + e);
    process.exit(errors.length ? 1 : 0);
})().catch((e) => { console.log('ERROR ' + e); process.exit(1); });
