-- Neovim as a real LSP client (headless): opens $TASK_FILE, attaches `$MAHERP lsp` with the built-in
-- client, waits for diagnostics and writes what Neovim received to $OUT_FILE, one JSON line each.
local maherp = os.getenv('MAHERP')
local file = os.getenv('TASK_FILE')
local out = os.getenv('OUT_FILE')
vim.cmd('edit ' .. vim.fn.fnameescape(file))
local buf = vim.api.nvim_get_current_buf()
local id = vim.lsp.start_client({
  name = 'maherp',
  cmd = { maherp, 'lsp' },
  root_dir = vim.fn.fnamemodify(file, ':h'),
})
vim.lsp.buf_attach_client(buf, id)
local got = vim.wait(30000, function() return #vim.diagnostic.get(buf) > 0 end, 50)
local f = assert(io.open(out, 'w'))
if got then
  for _, d in ipairs(vim.diagnostic.get(buf)) do
    local code = d.code
    if code == nil and d.user_data and d.user_data.lsp then code = d.user_data.lsp.code end
    f:write(vim.fn.json_encode({
      lnum = d.lnum, col = d.col, end_lnum = d.end_lnum, end_col = d.end_col,
      severity = d.severity, code = code, message = d.message, source = d.source,
    }) .. '\n')
  end
end
f:close()
vim.lsp.stop_client(id)
vim.wait(2000, function() return vim.lsp.client_is_stopped(id) end, 50)
vim.cmd('qa!')
