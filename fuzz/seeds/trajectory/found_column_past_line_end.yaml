start: [0 0]
segments:
  -  - . to@se4.9e-324g!222ments:
  -  - taor220.22222          '  ?  
>

                풍    [      풍    ['