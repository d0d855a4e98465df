# Tiny Town: a city-building game with resources, buildings and a market.
name: city
title: Tiny Town
device_class: phone
icon: building
state: {coins: 100, houses: 0, farms: 0, people: 0, day: 1, tax: 10, music_on: true, tutorial: true}
start: title
screens:
  - id: title
    title: Tiny Town
    enter_lines: 5
    widgets:
      - {id: trophy, kind: icon, icon: star, box: [316, 54, 404, 100], action: {lines: 2, goto: awards}}
      - {id: logo, kind: image, icon: city, height: 360}
      - {id: tagline, kind: text, text: "Build your own town"}
      - {id: play, kind: button, text: Play, action: {lines: 3, guard: "tutorial", goto: tutorial, then_lines: 1, else: {lines: 1, goto: town}}}
      - {id: options, kind: button, text: Options, action: {lines: 2, goto: options}}
  - id: tutorial
    title: How to play
    enter_lines: 4
    widgets:
      - {id: t1, kind: text, text: "Build houses for people"}
      - {id: t2, kind: text, text: "Farms feed your town"}
      - {id: t_img, kind: image, icon: house, height: 240}
      - {id: got_it, kind: button, text: Got it, action: {lines: 2, set: {tutorial: false}, goto: town, replace: true}}
  - id: town
    title: Day {day}
    enter_lines: 7
    widgets:
      - {id: stats, kind: text, text: "Coins {coins}  People {people}"}
      - {id: map, kind: image, icon: city, height: 300}
      - {id: build, kind: button, text: Build, action: {lines: 2, goto: build}}
      - {id: market_btn, kind: button, text: Market, action: {lines: 2, goto: market}}
      - id: next_day
        kind: button
        text: Next day
        action: {lines: 5, guard: "farms > 0", set: {day: "day + 1", coins: "coins + tax", people: "people + houses"},
                 then_lines: 3, else: {lines: 2, set: {day: "day + 1"}}}
  - id: build
    title: Build
    back_button: true
    enter_lines: 5
    widgets:
      - {id: b_info, kind: text, text: "{coins} coins available"}
      - id: buildings
        kind: list
        rows:
          - {text: House, subtitle: 30 coins, icon: house}
          - {text: Farm, subtitle: 40 coins, icon: leaf}
          - {text: Park, subtitle: 60 coins, icon: star}
          - {text: Factory, subtitle: 90 coins, icon: factory}
          - {text: Tower, subtitle: 150 coins, icon: building}
        row_action:
          handler: build.place
          lines: 4
          guard: "coins >= 30 and item < 2"
          set: {coins: "coins - 30", houses: "houses + 1"}
          then_lines: 3
          back: true
          else: {lines: 3, goto: no_money}
  - id: no_money
    title: Not possible
    modal: true
    enter_lines: 2
    widgets:
      - {id: nm_text, kind: text, text: "Not enough coins"}
      - {id: nm_ok, kind: button, text: OK, action: {lines: 1, back: true}}
  - id: market
    title: Market
    back_button: true
    enter_lines: 5
    widgets:
      - {id: m_text, kind: text, text: "Tax rate {tax}"}
      - {id: tax_slider, kind: slider, text: Tax, bind: tax, min: 0, max: 30}
      - id: sell
        kind: button
        text: Sell food
        action: {lines: 4, guard: "farms > 0 or houses > 1", set: {coins: "coins + 20"}, then_lines: 2, else: {lines: 2}}
      - id: buy_farm
        kind: button
        text: Buy farm
        action: {lines: 3, guard: "coins >= 40", set: {coins: "coins - 40", farms: "farms + 1"}, then_lines: 2, else: {lines: 2}}
  - id: options
    title: Options
    back_button: true
    enter_lines: 4
    widgets:
      - {id: music, kind: switch, text: Music, bind: music_on, action: {lines: 2, guard: "music_on", then_lines: 1, else: {lines: 1}}}
      - {id: tut, kind: checkbox, text: Show tutorial, bind: tutorial}
      - {id: reset, kind: button, text: Reset game, action: {lines: 4, set: {coins: 100, houses: 0, farms: 0, people: 0, day: 1}}}
  - id: awards
    title: Awards
    back_button: true
    enter_lines: 3
    widgets:
      - id: award_list
        kind: list
        rows: [First house, First farm, Ten people, Rich town, Week one, Tax master, Green town, Night owl]
        row_action: {handler: awards.open, lines: 2}
crashes:
  - {id: crash_tax_zero_day, screen: town, widget: next_day, when: "tax == 0 and farms > 0"}
  - {id: crash_tower_build, screen: build, widget: buildings, when: "item == 4 and coins >= 100"}
