# A robot whose name and source would end the page's <script> element if they were not escaped.
name: "</script><script>window.pwned = 1</script><!-- & \"quoted\""
source: "</script> dhik tests"
convention: standard
units: {length: mm, angle: deg}
joints:
  - {type: revolute, a: 300, alpha: 0, d: 100, theta: 0, limits: [-170, 170]}
  - {type: revolute, a: 200, alpha: 0, d: 0, theta: 0, limits: [-170, 170]}
