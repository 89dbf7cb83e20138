#!/usr/bin/python3
"""Screenshot of ilmr-lsp in a real editor for docs/EDITORS.md.

Runs Neovim (with tools/lsp/nvim/ilmr.lua) in a tmux pane on a task with
errors, waits for the server's diagnostics, opens the hover of `speed` (K),
captures the pane with its colours (tmux capture-pane -e) and draws it into a
PNG with DejaVu Sans Mono (python3-pil). Usage:
    /usr/bin/python3 scripts/editor_screenshot.py build/tools/lsp/ilmr-lsp docs/img/editors-nvim.png
"""
import os
import re
import subprocess
import sys
import tempfile
import time

from PIL import Image, ImageDraw, ImageFont

TASK = """// robot: moro
// Follow the corridor to the second door on the left.
followwall(midle)
speed(1.2)
doors = 0
counting = while(doors < 2)
  door = sensor(scanner,door,left)
  wait(door)
  doors = doors + 1
endwhile
wait(counting)
break(followwall)
"""

INIT = r"""
vim.o.termguicolors = true
vim.o.number = true
vim.o.signcolumn = 'yes'
vim.cmd('colorscheme default')
vim.cmd('syntax on')
vim.diagnostic.config({ virtual_text = { prefix = '●' }, severity_sort = true })
vim.cmd('highlight NormalFloat guibg=#30303c guifg=#e0e0e0')
vim.cmd('highlight FloatBorder guibg=#30303c guifg=#8080a0')
vim.lsp.handlers['textDocument/hover'] = vim.lsp.with(vim.lsp.handlers.hover, { border = 'rounded' })
vim.keymap.set('n', 'K', vim.lsp.buf.hover)
dofile(os.getenv('ILMR_NVIM_CONFIG'))
"""

COLS, ROWS = 100, 30
PALETTE = [(0, 0, 0), (205, 49, 49), (13, 188, 121), (229, 229, 16), (36, 114, 200), (188, 63, 188),
           (17, 168, 205), (229, 229, 229), (102, 102, 102), (241, 76, 76), (35, 209, 139),
           (245, 245, 67), (59, 142, 234), (214, 112, 214), (41, 184, 219), (255, 255, 255)]


def xterm256(n):
    if n < 16:
        return PALETTE[n]
    if n < 232:
        n -= 16
        steps = [0, 95, 135, 175, 215, 255]
        return (steps[n // 36], steps[(n // 6) % 6], steps[n % 6])
    g = 8 + (n - 232) * 10
    return (g, g, g)


def parse(lines, fg0, bg0):
    """ANSI text -> rows of (char, fg, bg, bold)."""
    rows = []
    fg, bg, bold, rev = fg0, bg0, False, False
    for line in lines:
        row = []
        i = 0
        while i < len(line):
            m = re.match(r'\x1b\[([0-9;:]*)m', line[i:])
            if m:
                codes = [int(c) if c else 0 for c in re.split('[;:]', m.group(1))] or [0]
                k = 0
                while k < len(codes):
                    c = codes[k]
                    if c == 0:
                        fg, bg, bold, rev = fg0, bg0, False, False
                    elif c == 1:
                        bold = True
                    elif c == 22:
                        bold = False
                    elif c == 7:
                        rev = True
                    elif c == 27:
                        rev = False
                    elif 30 <= c <= 37:
                        fg = PALETTE[c - 30]
                    elif 90 <= c <= 97:
                        fg = PALETTE[c - 90 + 8]
                    elif 40 <= c <= 47:
                        bg = PALETTE[c - 40]
                    elif 100 <= c <= 107:
                        bg = PALETTE[c - 100 + 8]
                    elif c == 39:
                        fg = fg0
                    elif c == 49:
                        bg = bg0
                    elif c in (38, 48) and k + 1 < len(codes):
                        if codes[k + 1] == 2 and k + 4 < len(codes):
                            col = tuple(codes[k + 2:k + 5])
                            k += 4
                        else:
                            col = xterm256(codes[k + 2])
                            k += 2
                        if c == 38:
                            fg = col
                        else:
                            bg = col
                    k += 1
                i += len(m.group(0))
                continue
            ch = line[i]
            row.append((ch, bg if rev else fg, fg if rev else bg, bold))
            i += 1
        rows.append(row)
    return rows


def main():
    server, out = sys.argv[1], sys.argv[2]
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    work = tempfile.mkdtemp(prefix='ilmr-shot-')
    task = os.path.join(work, 'find_door.ilmr')
    with open(task, 'w') as f:
        f.write(TASK)
    init = os.path.join(work, 'init.lua')
    with open(init, 'w') as f:
        f.write(INIT)
    env = dict(os.environ, ILMR_LSP=os.path.abspath(server),
               ILMR_NVIM_CONFIG=os.path.join(root, 'tools/lsp/nvim/ilmr.lua'), TERM='xterm-256color')
    name = 'ilmr-shot-%d' % os.getpid()
    tmux = ['tmux', '-L', name]
    subprocess.run(tmux + ['new-session', '-d', '-x', str(COLS), '-y', str(ROWS), 'nvim', '-n', '-u', init, task],
                   env=env, check=True)
    try:
        subprocess.run(tmux + ['set', '-g', 'default-terminal', 'xterm-256color'], check=False)
        time.sleep(3)  # the server starts and publishes
        subprocess.run(tmux + ['send-keys', '4G', '0', 'K'], check=True)
        time.sleep(2)
        ansi = subprocess.run(tmux + ['capture-pane', '-e', '-p'], capture_output=True, text=True, check=True).stdout
    finally:
        subprocess.run(tmux + ['kill-server'], check=False)
    rows = parse(ansi.split('\n')[:ROWS], (220, 220, 220), (24, 24, 28))
    font = ImageFont.truetype('/usr/share/fonts/truetype/dejavu/DejaVuSansMono.ttf', 15)
    bold = ImageFont.truetype('/usr/share/fonts/truetype/dejavu/DejaVuSansMono-Bold.ttf', 15)
    cw = int(font.getlength('M'))
    ch = 19
    img = Image.new('RGB', (cw * COLS + 16, ch * ROWS + 16), (24, 24, 28))
    d = ImageDraw.Draw(img)
    for y, row in enumerate(rows):
        x = 0
        for c, fg, bg, b in row:
            w = 2 if ord(c) > 0x2e80 else 1
            d.rectangle([8 + x * cw, 8 + y * ch, 8 + (x + w) * cw - 1, 8 + (y + 1) * ch - 1], fill=bg)
            d.text((8 + x * cw, 8 + y * ch), c, font=bold if b else font, fill=fg)
            x += w
    img.save(out)
    print(out)


if __name__ == '__main__':
    main()
