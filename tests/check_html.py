# Checks a report.html with Python's html.parser (used by test_compare and test_reproduce):
# every non-void element closed in order, every <img> a base64 PNG data: URI that
# decodes, no <script>, and per table id the <tbody> row count.
# Prints "table ID ROWS" lines and "images N"; exits 1 on any problem.
import base64, sys
from html.parser import HTMLParser
VOID = {"area","base","br","col","embed","hr","img","input","link","meta","source","track","wbr"}
class P(HTMLParser):
    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.stack, self.errors, self.tables, self.table, self.body, self.images = [], [], {}, None, False, 0
    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "img":
            src = a.get("src", "")
            if not src.startswith("data:image/png;base64,"):
                self.errors.append("image not embedded: " + src[:60])
            else:
                try:
                    base64.b64decode(src.split(",", 1)[1], validate=True)
                except Exception as e:
                    self.errors.append("bad base64: %s" % e)
            self.images += 1
        if tag in VOID:
            return
        self.stack.append(tag)
        if tag == "table":
            self.table = a.get("id", "?"); self.tables[self.table] = 0
        if tag == "tbody":
            self.body = True
        if tag == "tr" and self.body and self.table:
            self.tables[self.table] += 1
    def handle_endtag(self, tag):
        if tag in VOID:
            return
        if not self.stack or self.stack[-1] != tag:
            self.errors.append("unbalanced </%s> (open: %s)" % (tag, self.stack[-3:]))
            return
        self.stack.pop()
        if tag == "tbody": self.body = False
        if tag == "table": self.table = None
    def handle_data(self, data):
        if self.stack and self.stack[-1] == "script":
            self.errors.append("a script element")
p = P()
p.feed(open(sys.argv[1], encoding="utf-8").read())
p.close()
if p.stack: p.errors.append("unclosed: %s" % p.stack)
for k, v in p.tables.items(): print("table", k, v)
print("images", p.images)
for e in p.errors: print("ERROR", e)
sys.exit(1 if p.errors else 0)
